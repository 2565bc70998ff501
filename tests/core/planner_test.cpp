#include "coplan/planner.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace coplan {
namespace {

PlannerOptions Options(MotionLaw law) {
  PlannerOptions o;
  o.law = law;
  o.dwell = false;
  o.gain_x = o.gain_y = 1e-6;
  o.min_step_m = 0.0;
  return o;
}

// The info law: straight toward the target at max_step, exactly onto it when nearer, never
// stalled there (min_step along the last heading), never outside the allowed box.
TEST(Planner, InfoLawGoesStraightToTheTargetAtFullStepAndNeverStalls) {
  PlannerOptions o = Options(MotionLaw::kInfo);
  o.max_step_m = 0.045;
  o.min_step_m = 0.02;
  Planner p(o);
  PlannerInput in;
  in.center = Eigen::Vector2d(1.0, 1.0);
  in.has_info_target = true;
  in.info_target = Eigen::Vector2d(2.0, 1.0);
  PlannerStep s = p.Plan(in);
  EXPECT_NEAR(s.next_center.x(), 1.045, 1e-12);
  EXPECT_NEAR(s.next_center.y(), 1.0, 1e-12);
  EXPECT_TRUE(s.clamped);
  in.center = Eigen::Vector2d(1.97, 1.0);
  s = p.Plan(in);
  EXPECT_NEAR(s.next_center.x(), 2.0, 1e-12);  // 0.03 m: onto the target
  in.center = s.next_center;
  s = p.Plan(in);  // at the target: keeps its heading (+x) at min_step
  EXPECT_TRUE(s.stall_rule);
  EXPECT_NEAR((s.next_center - in.center).norm(), 0.02, 1e-12);
  EXPECT_GT(s.next_center.x(), 2.0);
  // A target outside the box is clamped to it; so is every step.
  in.center = Eigen::Vector2d(1.0, 1.0);
  in.info_target = Eigen::Vector2d(-5.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    s = p.Plan(in);
    ASSERT_GE(s.next_center.x(), p.lower().x() - 1e-12);
    in.center = s.next_center;
  }
  EXPECT_NEAR(in.center.x(), p.lower().x(), 0.02 + 1e-12);
  // A non-finite target or none: the never-stall step, finite.
  in.info_target = Eigen::Vector2d(NAN, 1.0);
  s = p.Plan(in);
  EXPECT_TRUE(s.next_center.allFinite());
}

TEST(Planner, DescendStepIsMinusKTimesErrorTimesErrorGradient) {
  Planner p(Options(MotionLaw::kDescend));
  PlannerInput in;
  in.center = Eigen::Vector2d(1.5, 1.5);
  in.z_hat = 150;
  in.z_bar = 50;  // e = 100
  in.grad_hat = Eigen::Vector2d(100, -50);
  in.grad_bar = Eigen::Vector2d(0, 50);  // e_r = (100, -100)
  const PlannerStep s = p.Plan(in);
  // -K e e_r = -1e-6 * 100 * (100, -100) = (-0.01, 0.01): inside the step limits, not clamped.
  EXPECT_NEAR(s.next_center.x() - 1.5, -0.01, 1e-15);
  EXPECT_NEAR(s.next_center.y() - 1.5, 0.01, 1e-15);
  EXPECT_FALSE(s.clamped);
  EXPECT_FALSE(s.stall_rule);
  // The motion term of the Lyapunov difference (14) is -K e^2 |e_r|^2 <= 0.
  const Eigen::Vector2d er = in.grad_hat - in.grad_bar;
  EXPECT_LT(100.0 * er.dot(s.next_center - in.center), 0.0);
}

TEST(Planner, AscendGoesTheOtherWayAndStepsAreClamped) {
  PlannerOptions o = Options(MotionLaw::kAscend);
  o.gain_x = o.gain_y = 1.0;  // huge: the step limit must act
  Planner p(o);
  PlannerInput in;
  in.center = Eigen::Vector2d(1.5, 1.5);
  in.z_hat = 150;
  in.grad_hat = Eigen::Vector2d(100, 0);
  const PlannerStep s = p.Plan(in);
  EXPECT_TRUE(s.clamped);
  EXPECT_NEAR((s.next_center - in.center).norm(), o.max_step_m, 1e-12);
  EXPECT_GT(s.next_center.x(), 1.5);  // e e_r > 0: ascend moves along +x
}

TEST(Planner, NeverStallsWhenTheLawVanishes) {
  PlannerOptions o = Options(MotionLaw::kAscend);
  o.min_step_m = 0.02;
  Planner p(o);
  PlannerInput in;
  in.center = Eigen::Vector2d(1.0, 1.0);  // zero error, zero gradient
  for (int k = 0; k < 50; ++k) {
    const PlannerStep s = p.Plan(in);
    EXPECT_TRUE(s.stall_rule);
    EXPECT_GE((s.next_center - in.center).norm(), o.min_step_m - 1e-12);
    in.center = s.next_center;
  }
}

TEST(Planner, KeepsTheFormationInsideTheDomainAndDwellsWhenAsked) {
  PlannerOptions o = Options(MotionLaw::kAscend);
  o.dwell = true;
  Planner p(o);
  PlannerInput in;
  in.center = Eigen::Vector2d(0.45, 3.0);
  in.grad_hat = Eigen::Vector2d(-1e3, 1e3);
  in.z_hat = 1e3;
  for (int k = 0; k < 100; ++k) {
    const PlannerStep s = p.Plan(in);
    if (k % 2 == 0) {
      EXPECT_EQ(s.next_center, in.center);  // dwell step
    }
    EXPECT_TRUE((s.next_center.array() >= p.lower().array() - 1e-12).all());
    EXPECT_TRUE((s.next_center.array() <= p.upper().array() + 1e-12).all());
    in.shift_m = (s.next_center - in.center).norm();  // agents that arrive at once, as the filter reports them
    in.center = s.next_center;
  }
}

// Robots act on a waypoint a step late and need more than a step to reach it. The dwell holds
// the formation where it was sent (not where it was measured on its way, which would call it
// back) until a step's shift says it has settled, so that two readings in a row are taken still;
// a formation that never settles moves after kMaxDwellHolds holds.
TEST(Planner, DwellHoldsALaggingFormationWhereItWasSentUntilItSettles) {
  PlannerOptions o = Options(MotionLaw::kAscend);
  o.dwell = true;
  o.min_step_m = 0.02;
  o.max_step_m = 0.045;
  const double tol = SettledTolerance(o);
  EXPECT_DOUBLE_EQ(tol, 0.01);
  Planner p(o);
  PlannerInput in;
  in.center = Eigen::Vector2d(1.0, 1.0);
  in.grad_hat = Eigen::Vector2d(1e3, 0.0);
  in.z_hat = 1e3;
  // The robots: a waypoint planned at step k is started at k + 1 and reached at k + 3, halfway at k + 2.
  Eigen::Vector2d at = in.center, from = at, to = at;
  int started = -1, moves = 0, still_pairs = 0;
  Eigen::Vector2d last_reading = at;
  for (int k = 0; k < 60; ++k) {
    const Eigen::Vector2d prev = at;
    if (started >= 0 && k == started + 1) at = 0.5 * (from + to);
    if (started >= 0 && k >= started + 2) at = to;
    in.shift_m = (at - prev).norm();
    in.center = at;
    if (k > 0 && in.shift_m == 0 && (at - last_reading).norm() == 0 && started >= 0 && at == to) ++still_pairs;
    last_reading = at;
    const PlannerStep s = p.Plan(in);
    if ((s.next_center - to).norm() > 1e-12) {  // a move
      ++moves;
      // Only once the formation has arrived and held still for a step.
      EXPECT_EQ(at, to) << "step " << k;
      EXPECT_LE(in.shift_m, tol) << "step " << k;
      from = at;
      to = s.next_center;
      started = k + 1;
    } else if (started >= 0 && at != to) {
      EXPECT_EQ(s.next_center, to) << "step " << k << ": a formation on its way is held where it was sent";
    }
  }
  // A move every 4 steps (started, halfway, arrived, settled), each followed by a still pair.
  EXPECT_GE(moves, 60 / 4 - 1);
  EXPECT_GE(still_pairs, moves - 1);
  // Never settling (a shift beyond the tolerance every step): a move after kMaxDwellHolds holds.
  Planner q(o);
  in.center = Eigen::Vector2d(1.0, 1.0);
  in.shift_m = 0;
  Eigen::Vector2d sent = in.center;
  int holds = 0, gaps = 0;
  for (int k = 0; k < 40; ++k) {
    const PlannerStep s = q.Plan(in);
    const bool moved = (s.next_center - in.center).norm() > 2 * tol;  // a hold is within tol of it, a move 4.5 cm off
    EXPECT_TRUE(moved || k == 0 || (s.next_center - sent).norm() < 1e-12) << "step " << k << ": held where sent";
    sent = s.next_center;
    in.center = sent + ((k % 2) ? 1.0 : -1.0) * Eigen::Vector2d(tol, 0.0);  // jitter about it, 2 tol a step
    in.shift_m = 2 * tol;
    if (moved) {
      if (gaps > 0) EXPECT_EQ(holds, kMaxDwellHolds) << "step " << k;
      ++gaps;
      holds = 0;
    } else {
      ++holds;
    }
  }
  EXPECT_GE(gaps, 40 / (kMaxDwellHolds + 1) - 1);
}

TEST(Planner, LawnmowerMovesAtTheStepLimitAndSweepsTheDomain) {
  PlannerOptions o = Options(MotionLaw::kLawnmower);
  Planner p(o);
  PlannerInput in;
  in.center = p.lower();
  double ymax = 0;
  for (int k = 0; k < 2000; ++k) {
    const PlannerStep s = p.Plan(in);
    EXPECT_LE((s.next_center - in.center).norm(), o.max_step_m + 1e-12);
    in.center = s.next_center;
    ymax = std::max(ymax, in.center.y());
  }
  EXPECT_GT(ymax, p.upper().y() - o.lawnmower_spacing_m);
}

// The random-walk baseline: full-length steps (short only where the wall clamps them), inside the
// domain, the same path for the same seed and another for another seed.
TEST(Planner, RandomWalkStepsAtTheLimitStaysInsideAndFollowsItsSeed) {
  auto walk = [](uint64_t seed) {
    PlannerOptions o;
    o.law = MotionLaw::kRandomWalk;
    o.dwell = false;
    o.seed = seed;
    Planner p(o);
    PlannerInput in;
    in.center = Eigen::Vector2d(1.75, 1.75);
    std::vector<Eigen::Vector2d> path;
    int full = 0;
    for (int k = 0; k < 400; ++k) {
      const PlannerStep s = p.Plan(in);
      EXPECT_TRUE((s.next_center.array() >= p.lower().array() - 1e-12).all());
      EXPECT_TRUE((s.next_center.array() <= p.upper().array() + 1e-12).all());
      const double len = (s.next_center - in.center).norm();
      EXPECT_LE(len, o.max_step_m + 1e-12);
      if (!s.clamped) {
        EXPECT_NEAR(len, o.max_step_m, 1e-12);
        ++full;
      }
      in.center = s.next_center;
      path.push_back(in.center);
    }
    EXPECT_GT(full, 300) << "most steps are not at a wall";
    return path;
  };
  const auto a = walk(5), b = walk(5), c = walk(6);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(Agents, MoveAtMostTheSpeedLimitAndFormationSlotsAreAssigned) {
  const Eigen::Vector2d a(0, 0), b(1, 0);
  EXPECT_NEAR((MoveToward(a, b, 0.05, 1.0) - a).norm(), 0.05, 1e-15);
  EXPECT_EQ(MoveToward(a, Eigen::Vector2d(0.01, 0), 0.05, 1.0), Eigen::Vector2d(0.01, 0));
  FormationController fc({{0, 0}, {0.3, 0}, {-0.15, 0.26}});
  // Agents listed in a shuffled order relative to the slots get the matching slots.
  fc.Assign({{-0.15, 0.26}, {0, 0}, {0.3, 0}}, Eigen::Vector2d(0, 0));
  EXPECT_EQ(fc.slots(), (std::vector<int>{2, 0, 1}));
  EXPECT_NEAR((fc.Waypoint(0, Eigen::Vector2d(1, 1)) - Eigen::Vector2d(0.85, 1.26)).norm(), 0, 1e-12);
}

}  // namespace
}  // namespace coplan
