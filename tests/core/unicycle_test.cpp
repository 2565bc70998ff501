// coplan-robot-sim's unicycle: the lag, the limits, arrival.
#include "coplan/unicycle.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace coplan {
namespace {

constexpr double kTol = 1e-9;  // exact arithmetic bounds (clamps), not approximations

UnicycleLimits Limits() {
  UnicycleLimits l;
  l.max_speed_m_s = 0.1;
  l.max_accel_m_s2 = 0.2;
  l.max_turn_rad_s = 2.0;
  l.lag_s = 1.0;
  return l;
}

TEST(Unicycle, ActsOnAGoalOnlyAfterTheLagAndArrives) {
  Unicycle u(UnicycleState{}, Limits());
  u.Goal(0.0, 0.3, 0.4, 0.05);
  u.AdvanceTo(0.999);
  EXPECT_EQ(u.state().x_m, 0.0);  // not moved during the lag
  EXPECT_EQ(u.state().y_m, 0.0);
  u.AdvanceTo(30.0);
  EXPECT_NEAR(u.state().x_m, 0.3, Unicycle::kArrivedM);
  EXPECT_NEAR(u.state().y_m, 0.4, Unicycle::kArrivedM);
  u.AdvanceTo(40.0);
  EXPECT_LE(u.state().speed_m_s, kTol);  // stopped there, not circling
}

TEST(Unicycle, KeepsItsSpeedAccelerationAndTurnLimits) {
  UnicycleLimits l = Limits();
  l.lag_s = 0;
  Unicycle u(UnicycleState{}, l);
  u.Goal(0.0, -1.0, 0.2, 0.5);  // behind it: it must turn; the goal's limit above the robot's own
  double last_speed = 0, last_heading = 0;
  for (int i = 1; i <= 2000; ++i) {
    u.AdvanceTo(i * Unicycle::kMaxDtS);
    const UnicycleState& s = u.state();
    EXPECT_LE(s.speed_m_s, l.max_speed_m_s + kTol);
    EXPECT_LE(std::abs(s.speed_m_s - last_speed), l.max_accel_m_s2 * Unicycle::kMaxDtS + kTol);
    EXPECT_LE(std::abs(std::remainder(s.heading_rad - last_heading, 2 * M_PI)),
              l.max_turn_rad_s * Unicycle::kMaxDtS + kTol);
    last_speed = s.speed_m_s;
    last_heading = s.heading_rad;
  }
  EXPECT_NEAR(u.state().x_m, -1.0, Unicycle::kArrivedM);
  EXPECT_NEAR(u.state().y_m, 0.2, Unicycle::kArrivedM);
}

TEST(Unicycle, ANewerGoalReplacesTheOneBeingDrivenTo) {
  UnicycleLimits l = Limits();
  l.lag_s = 0.5;
  Unicycle u(UnicycleState{}, l);
  u.Goal(0.0, 1.0, 0.0, 0.1);
  u.Goal(2.0, 0.0, 0.0, 0.1);  // back home, acted on from 2.5 s
  u.AdvanceTo(2.5);
  const double out = u.state().x_m;
  EXPECT_GT(out, 0.1);
  u.AdvanceTo(60.0);
  EXPECT_NEAR(u.state().x_m, 0.0, Unicycle::kArrivedM);
  EXPECT_THROW(Unicycle(UnicycleState{}, UnicycleLimits{0.0, 1, 1, 1, 0}), std::invalid_argument);
  EXPECT_THROW(Unicycle(UnicycleState{}, UnicycleLimits{0.1, 1, 1, 1, -1}), std::invalid_argument);
}

TEST(Unicycle, FollowsVelocityCommandsWithinItsLimitsAfterTheLagAndHalts) {
  Unicycle u(UnicycleState{}, Limits());
  u.Command(0.0, 0.05, 0.0);
  u.AdvanceTo(0.999);
  EXPECT_EQ(u.state().x_m, 0.0);  // not moved during the lag
  u.AdvanceTo(5.0);
  EXPECT_NEAR(u.state().speed_m_s, 0.05, kTol);  // reached at 0.2 m/s^2 within 0.25 s
  EXPECT_NEAR(u.state().y_m, 0.0, kTol);
  u.Command(5.0, 1.0, 9.0);  // beyond the limits: clamped
  u.AdvanceTo(6.5);
  EXPECT_LE(u.state().speed_m_s, Limits().max_speed_m_s + kTol);
  const double h = u.state().heading_rad;
  u.AdvanceTo(6.6);
  EXPECT_NEAR(std::remainder(u.state().heading_rad - h, 2 * M_PI), Limits().max_turn_rad_s * 0.1, 1e-6);
  u.Command(6.6, -0.1, 0.0);  // no reverse
  u.AdvanceTo(9.0);
  EXPECT_NEAR(u.state().speed_m_s, 0.0, kTol);
  u.Command(9.0, 0.1, 0.0);
  u.AdvanceTo(12.0);
  EXPECT_GT(u.state().speed_m_s, 0.09);
  u.Halt();  // a watchdog: at once, braking at the acceleration limit (0.1 m/s in 0.5 s)
  u.AdvanceTo(12.49);
  EXPECT_GT(u.state().speed_m_s, 0.0);
  u.AdvanceTo(12.6);
  EXPECT_EQ(u.state().speed_m_s, 0.0);
}

}  // namespace
}  // namespace coplan
