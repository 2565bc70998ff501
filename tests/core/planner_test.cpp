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
    in.center = s.next_center;
  }
}

// Robots act on a waypoint a step late and need more than a step to reach it: when the dwell
// holds them they are measured on their way. The hold keeps the formation where the last move
// sent it; a hold at the measured centre called such a robot back to where it was mid-move, so
// that it never stood still. A formation measured at its waypoint holds where it is measured.
TEST(Planner, DwellHoldsALaggingFormationWhereItWasSent) {
  PlannerOptions o = Options(MotionLaw::kAscend);
  o.dwell = true;
  o.min_step_m = 0.02;
  o.max_step_m = 0.045;
  Planner p(o);
  PlannerInput in;
  in.center = Eigen::Vector2d(1.0, 1.0);
  in.grad_hat = Eigen::Vector2d(1e3, 0.0);
  in.z_hat = 1e3;
  // The robots: a waypoint planned at step k is started at k + 1 and reached at k + 3, halfway at k + 2.
  Eigen::Vector2d at = in.center, from = at, to = at;
  int started = -1, holds_on_the_way = 0;
  for (int k = 0; k < 40; ++k) {
    if (started >= 0 && k == started + 1) at = 0.5 * (from + to);
    if (started >= 0 && k >= started + 2) at = to;
    in.center = at;
    const PlannerStep s = p.Plan(in);
    if (k % 2 == 0) {  // a hold
      EXPECT_EQ(s.next_center, (at - to).norm() > kAtTargetM ? to : at) << "step " << k;
      holds_on_the_way += (at - to).norm() > kAtTargetM;
    } else {  // a move: from where the formation is measured
      EXPECT_NEAR((s.next_center - at).norm(), o.max_step_m, 1e-12) << "step " << k;
      from = at;
      to = s.next_center;
      started = k + 1;
    }
  }
  EXPECT_GE(holds_on_the_way, 40 / 2 - 1);  // every hold after the first move met the robots on their way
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
