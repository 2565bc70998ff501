// The inbound rules (inbound.hpp): a well-formed sample of each type passes, and each kind of
// violation is refused naming its field.
#include "coplan/inbound.hpp"

#include <limits>

#include <gtest/gtest.h>

namespace coplan {
namespace {

const double kNan = std::numeric_limits<double>::quiet_NaN();

InboundBounds Bounds() {
  InboundBounds b;
  b.agents = 4;
  b.formations = 2;
  b.steps = 100;
  b.terms = 2;
  b.max_grid_nodes = 64;
  return b;
}

template <class T>
void ExpectRefused(const T& s, const std::string& field) {
  const std::string why = WhyInadmissible(s, Bounds());
  EXPECT_EQ(why.rfind(field, 0), 0u) << "expected a refusal naming " << field << ", got '" << why << "'";
}

TEST(Inbound, BoundsThemselvesAreChecked) {
  std::string why;
  EXPECT_TRUE(Bounds().IsValid(&why));
  InboundBounds b = Bounds();
  b.formations = 5;  // more formations than agents
  EXPECT_FALSE(b.IsValid(&why));
}

TEST(Inbound, MeasurementIdsPositionAndValue) {
  wire::Measurement m;
  m.agent_id = 3;
  m.formation_id = 1;
  m.step = 99;
  m.x_m = 1;
  m.y_m = 2;
  m.value = 400;
  m.noise_std = 20;
  m.valid = true;
  EXPECT_EQ(WhyInadmissible(m, Bounds()), "");
  wire::Measurement invalid = m;
  invalid.valid = false;
  invalid.value = kNan;  // an invalid reading's value is not used
  EXPECT_EQ(WhyInadmissible(invalid, Bounds()), "");
  auto bad = m;
  bad.agent_id = 4;
  ExpectRefused(bad, "agent_id 4: not in 0..3");
  bad = m;
  bad.formation_id = -1;
  ExpectRefused(bad, "formation_id -1");
  bad = m;
  bad.step = 101;  // 100 is the state after the last step
  ExpectRefused(bad, "step 101");
  bad = m;
  bad.y_m = kNan;
  ExpectRefused(bad, "y_m");
  bad = m;
  bad.value = std::numeric_limits<double>::infinity();
  ExpectRefused(bad, "value");
  bad = m;
  bad.noise_std = -1;
  ExpectRefused(bad, "noise_std");
  bad = m;
  bad.pos_std_m = -0.01;
  ExpectRefused(bad, "pos_std_m");
  bad.pos_std_m = kNan;
  ExpectRefused(bad, "pos_std_m");
  InboundBounds box = Bounds();
  box.x_lo = box.y_lo = 0, box.x_hi = 3, box.y_hi = 4;  // diagonal 5 m
  bad = m;
  bad.pos_std_m = 5.0;
  EXPECT_EQ(WhyInadmissible(bad, box), "");
  bad.pos_std_m = 5.01;  // beyond the box's diagonal: says nothing of where the reading was
  EXPECT_NE(WhyInadmissible(bad, box).find("pos_std_m 5.01"), std::string::npos);
}

// Defence in depth without security: positions outside the domain's box, readings and theta
// beyond any physical value are refused.
TEST(Inbound, PositionsReadingsAndThetaAreBounded) {
  InboundBounds b = Bounds();
  b.x_lo = b.y_lo = -1;
  b.x_hi = b.y_hi = 4.5;
  wire::Waypoint w;
  w.x_m = 4.4;
  w.y_m = -0.9;
  EXPECT_EQ(WhyInadmissible(w, b), "");
  w.x_m = 40;
  EXPECT_EQ(WhyInadmissible(w, b).rfind("position (40, -0.9): outside the domain", 0), 0u) << WhyInadmissible(w, b);
  wire::Measurement m;
  m.x_m = m.y_m = 1;
  m.valid = true;
  m.value = 1e300;
  EXPECT_EQ(WhyInadmissible(m, b).rfind("value 1e+300: beyond", 0), 0u) << WhyInadmissible(m, b);
  wire::Parameters p;
  p.terms = "lap,z_x";
  p.theta = {1e300, 0};
  p.cov = {1, 0, 0, 1};
  EXPECT_EQ(WhyInadmissible(p, b).rfind("theta[] 1e+300: beyond", 0), 0u) << WhyInadmissible(p, b);
  wire::MapProbe pr;
  pr.has_target = true;
  pr.target_x_m = -5;
  EXPECT_EQ(WhyInadmissible(pr, b).rfind("position (-5, 0)", 0), 0u) << WhyInadmissible(pr, b);
  b.x_hi = -2;  // an empty box
  std::string why;
  EXPECT_FALSE(b.IsValid(&why));
}

TEST(Inbound, ParametersSizesFollowTheMissionsTerms) {
  wire::Parameters p;
  p.formation_id = 0;
  p.step = 5;
  p.terms = "lap,z_x";
  p.theta = {0.004, 0.01};
  p.cov = {1, 0, 0, 1};
  EXPECT_EQ(WhyInadmissible(p, Bounds()), "");
  auto bad = p;
  bad.theta.resize(100);
  ExpectRefused(bad, "theta: 100 values, expected 2");
  bad = p;
  bad.cov.resize(3);
  ExpectRefused(bad, "cov: 3 values");
  bad = p;
  bad.cov_robust.resize(5);
  ExpectRefused(bad, "cov_robust");
  bad = p;
  bad.terms = "lap";
  ExpectRefused(bad, "terms (names)");
  // Bounded by physics: a covariance finite, a variance not negative (a covariance may be).
  bad = p;
  bad.cov[3] = -1;
  ExpectRefused(bad, "cov[] (a variance)");
  bad = p;
  bad.cov[1] = kNan;
  ExpectRefused(bad, "cov[]: not a finite number");
  bad = p;
  bad.cov[1] = -0.5;
  EXPECT_EQ(WhyInadmissible(bad, Bounds()), "");
  bad = p;
  bad.cov_robust = {1, 0, 0, -2};
  ExpectRefused(bad, "cov_robust[] (a variance)");
}

TEST(Inbound, CenterEstimateLostAgentsAreAgents) {
  wire::CenterEstimate e;
  e.formation_id = 1;
  e.step = 0;
  e.lost_agents = {0, 3};
  EXPECT_EQ(WhyInadmissible(e, Bounds()), "");
  auto bad = e;
  bad.lost_agents = {9};
  ExpectRefused(bad, "lost_agents[] 9");
  bad = e;
  bad.lost_agents.assign(5, 0);
  ExpectRefused(bad, "lost_agents (count) 5");
  bad = e;
  bad.center_x_m = kNan;
  ExpectRefused(bad, "center_x_m");
}

// A valid estimate is bounded by physics before use (the hardening issue's q_now = 1e13 made the
// map 1e13 off): its field value within the sensor's range, every number finite, its variances
// not negative. An estimate marked invalid is not used, so its numbers are not checked.
TEST(Inbound, AValidEstimateIsBoundedByPhysics) {
  wire::CenterEstimate e;
  e.formation_id = 0;
  e.valid = true;
  e.q_now = {420, 1, -2, 0.5, 0.5, 0};
  e.cov_upper.fill(0);
  for (int i = 0, at = 0; i < 12; at += 12 - i, ++i) e.cov_upper[at] = 1;  // the diagonal
  EXPECT_EQ(WhyInadmissible(e, Bounds()), "");
  auto bad = e;
  bad.q_now[0] = 1e13;
  ExpectRefused(bad, "q_now[] 1e+13: beyond +-1e+12");
  EXPECT_EQ(RefusalReason(WhyInadmissible(bad, Bounds())), "q_now");
  bad = e;
  bad.q_now[4] = kNan;
  ExpectRefused(bad, "q_now[]: not a finite number");
  bad = e;
  bad.cov_upper[12] = -1;  // (1, 1): a negative variance
  ExpectRefused(bad, "cov_upper[] (a variance)");
  EXPECT_EQ(RefusalReason(WhyInadmissible(bad, Bounds())), "cov_upper");
  bad = e;
  bad.cov_upper[1] = -1;  // (0, 1): a covariance may be negative
  EXPECT_EQ(WhyInadmissible(bad, Bounds()), "");
  bad = e;
  bad.has_prev = true;
  bad.q_prev[0] = kNan;
  ExpectRefused(bad, "q_prev[]");
  bad = e;
  bad.valid = false;  // marked invalid: not used, not checked
  bad.q_now[0] = kNan;
  EXPECT_EQ(WhyInadmissible(bad, Bounds()), "");
  InboundBounds lab = Bounds();  // a sensor that saturates at 10000: its range bounds the estimate
  lab.max_abs_reading = 2e4;
  bad = e;
  bad.q_now[0] = 1e12;
  EXPECT_NE(WhyInadmissible(bad, lab), "");
}

TEST(Inbound, FieldMapValuesMatchItsGrid) {
  wire::FieldMap m;
  m.nx = 8;
  m.ny = 4;
  m.dx_m = m.dy_m = 0.05;
  m.values.assign(32, 1.0f);
  EXPECT_EQ(WhyInadmissible(m, Bounds()), "");
  auto bad = m;
  bad.values.resize(31);
  ExpectRefused(bad, "values: 31 values, expected 32");
  bad = m;
  bad.nx = 65;
  ExpectRefused(bad, "nx 65");
  bad = m;
  bad.dx_m = 0;
  ExpectRefused(bad, "dx_m");
  bad = m;
  bad.std_values.resize(3);
  ExpectRefused(bad, "std_values");
}

TEST(Inbound, WaypointStatusProbeAndConsensus) {
  wire::Waypoint w;
  w.agent_id = 1;
  w.x_m = 1;
  w.y_m = 1;
  w.max_speed_m_s = 0.05;
  EXPECT_EQ(WhyInadmissible(w, Bounds()), "");
  auto bw = w;
  bw.x_m = kNan;
  ExpectRefused(bw, "x_m");
  bw = w;
  bw.max_speed_m_s = -0.1;
  ExpectRefused(bw, "max_speed_m_s");

  wire::AgentStatus st;
  st.agent_id = 2;
  EXPECT_EQ(WhyInadmissible(st, Bounds()), "");
  st.speed_limit_m_s = kNan;
  ExpectRefused(st, "speed_limit_m_s");
  st.speed_limit_m_s = 0.05;
  st.health = wire::kHealthRejoining;
  EXPECT_EQ(WhyInadmissible(st, Bounds()), "");
  st.health = wire::kHealthLast + 1;  // no such state
  ExpectRefused(st, "health");

  wire::MapProbe pr;
  pr.z_bar = kNan;  // no map yet: a probe may say so
  EXPECT_EQ(WhyInadmissible(pr, Bounds()), "");
  pr.has_target = true;
  pr.target_y_m = kNan;
  ExpectRefused(pr, "target_y_m");

  wire::ConsensusMsg c;
  c.agent_id = 0;
  c.degree = 3;
  c.live = 4;
  EXPECT_EQ(WhyInadmissible(c, Bounds()), "");
  auto bc = c;
  bc.degree = 4;
  ExpectRefused(bc, "degree 4");
  bc = c;
  bc.live = 0;
  ExpectRefused(bc, "live 0");
  bc = c;
  bc.phase = 3;
  ExpectRefused(bc, "phase 3");
  // The kind-dispatched form gives the same verdict.
  EXPECT_EQ(WhyInadmissible(wire::TopicKind::kConsensusMsg, &bc, Bounds()), WhyInadmissible(bc, Bounds()));
}

TEST(Inbound, StepWindowRefusesStaleAndFutureSamples) {
  StepWindow none;                                     // no ahead side
  EXPECT_EQ(WhyOutsideWindow(84, 100, -1, none), "");  // exactly `behind` (16) steps old: kept
  EXPECT_EQ(WhyOutsideWindow(83, 100, -1, none).rfind("step 83: stale", 0), 0u);
  EXPECT_EQ(WhyOutsideWindow(100000, 100, -1, none), "");
  EXPECT_EQ(WhyOutsideWindow(0, -1, -1, none), "");  // not started (a restarted agent before it rejoins)
  StepWindow realtime;
  realtime.ahead = 40;
  EXPECT_EQ(WhyOutsideWindow(140, 100, 100, realtime), "");
  EXPECT_EQ(
      WhyOutsideWindow(141, 100, 100, realtime).rfind("step 141: more than 40 steps beyond the mission's step 100", 0),
      0u);
  // Before the mission's start (the clock at -1, the process at no step): step 0's rule.
  EXPECT_EQ(WhyOutsideWindow(40, -1, -1, realtime), "");
  EXPECT_EQ(RefusalReason(WhyOutsideWindow(41, -1, -1, realtime)), "future");
  // The mission's step, not the process's own, bounds the future: a lagging process keeps current samples.
  EXPECT_EQ(WhyOutsideWindow(130, 10, 128, realtime), "");
  // Lockstep: the agents' evidence or the process's own step, whichever is further on.
  StepWindow lockstep;
  lockstep.ahead = kLockstepAhead;
  EXPECT_EQ(WhyOutsideWindow(100 + kLockstepAhead, 100, 90, lockstep), "");
  EXPECT_EQ(RefusalReason(WhyOutsideWindow(101 + kLockstepAhead, 100, 90, lockstep)), "future");
  EXPECT_EQ(RefusalReason(WhyOutsideWindow(570, 100, 100, lockstep)), "future");  // four rogue waypoints
  EXPECT_EQ(WhyOutsideWindow(302, 100, 301, lockstep), "");  // a resumed process finds the mission where the others are
  EXPECT_EQ(WhyOutsideWindow(kLockstepAhead, -1, -1, lockstep), "");
  EXPECT_EQ(RefusalReason(WhyOutsideWindow(kLockstepAhead + 1, -1, -1, lockstep)), "future");
  // No overflow at the int limits (fuzz_inbound found clock + ahead overflowing).
  EXPECT_EQ(WhyOutsideWindow(std::numeric_limits<int>::max(), 0, std::numeric_limits<int>::max(), realtime), "");
  EXPECT_EQ(WhyOutsideWindow(std::numeric_limits<int>::min(), std::numeric_limits<int>::max(), -1, none)
                .rfind("step -2147483648: stale", 0),
            0u);
  EXPECT_FALSE(Windowed(wire::TopicKind::kAgentStatus));
  EXPECT_TRUE(Windowed(wire::TopicKind::kMeasurement));
  EXPECT_TRUE(Windowed(wire::TopicKind::kWaypoint));
}

TEST(Inbound, StepEvidenceIsTwoOtherAgentsAtTheirLatestStep) {
  StepEvidence e(4);
  EXPECT_EQ(e.Step(), -1);
  e.SetSelf(0);
  e.Heard(0, 500);  // the receiver's own status is no evidence
  EXPECT_EQ(e.Step(), -1);
  e.Heard(1, 570);  // one status alone (a forged one) moves nothing
  EXPECT_EQ(e.Step(), -1);
  e.Heard(2, 100);
  e.Heard(3, 101);
  EXPECT_EQ(e.Step(), 101);  // two agents at 101 or beyond
  e.Heard(2, 300);
  e.Heard(3, 301);
  EXPECT_EQ(e.Step(), 301);
  e.Heard(1, 10);  // the latest status, not the highest (a restarted agent goes back)
  EXPECT_EQ(e.Step(), 300);
  e.Heard(7, 1000);  // not agents of this mission
  e.Heard(-1, 1000);
  EXPECT_EQ(e.Step(), 300);
  StepEvidence pair(2);  // the one other agent is the evidence
  pair.SetSelf(1);
  pair.Heard(0, 42);
  EXPECT_EQ(pair.Step(), 42);
  StepEvidence mapper(3);  // not an agent: every agent is evidence
  mapper.Heard(0, 5);
  EXPECT_EQ(mapper.Step(), -1);
  mapper.Heard(2, 7);
  EXPECT_EQ(mapper.Step(), 5);
}

TEST(Inbound, AgentsFollowOnlyPointsInsideTheDomain) {
  EXPECT_TRUE(InsideDomain(0, 0, 10, 20));
  EXPECT_TRUE(InsideDomain(10, 20, 10, 20));
  EXPECT_TRUE(InsideDomain(-0.5 * kDomainEdgeTolM, 20 + 0.5 * kDomainEdgeTolM, 10, 20));  // roundoff at the wall
  EXPECT_FALSE(InsideDomain(-2 * kDomainEdgeTolM, 5, 10, 20));
  EXPECT_FALSE(InsideDomain(5, 20.5, 10, 20));  // inside the inbound margin, outside the domain
  EXPECT_FALSE(InsideDomain(kNan, 5, 10, 20));
  EXPECT_FALSE(InsideDomain(5, std::numeric_limits<double>::infinity(), 10, 20));
}

TEST(Inbound, RefusalsAreCountedPerReason) {
  wire::Parameters p;
  p.formation_id = 0;
  p.terms = "lap,z";
  p.theta = {1e300, 0};
  p.cov = {1, 0, 0, 1};
  EXPECT_EQ(RefusalReason(WhyInadmissible(p, Bounds())), "theta");
  wire::Waypoint w;
  w.agent_id = 9;
  EXPECT_EQ(RefusalReason(WhyInadmissible(w, Bounds())), "agent_id");
  w.agent_id = 0;
  w.x_m = kNan;
  EXPECT_EQ(RefusalReason(WhyInadmissible(w, Bounds())), "x_m");
  StepWindow rt;
  rt.ahead = 4;
  EXPECT_EQ(RefusalReason(WhyOutsideWindow(1, 50, -1, rt)), "stale");
  EXPECT_EQ(RefusalReason(WhyOutsideWindow(60, 50, 50, rt)), "future");
}

TEST(Inbound, RefusalsAreLoggedAtPowersOfTen) {
  int logged = 0;
  for (long long n = 1; n <= 100000; ++n) logged += IsPowerOfTen(n);
  EXPECT_EQ(logged, 6);  // 1, 10, ..., 100000
  EXPECT_FALSE(IsPowerOfTen(0));
  EXPECT_FALSE(IsPowerOfTen(std::numeric_limits<long long>::max()));  // no overflow on the way
  EXPECT_TRUE(IsPowerOfTen(1000000000000000000LL));
}

}  // namespace
}  // namespace coplan
