// agent.motion = ros2_twist's tracking controller and the odometry's yaw.
#include "coplan/tracking.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace coplan {
namespace {

TrackingLimits Limits() {
  TrackingLimits l;
  l.max_speed_m_s = 0.05;
  l.max_turn_rad_s = 1.0;
  l.heading_gain_1_s = 2.0;
  l.horizon_s = 1.0;
  return l;
}

TEST(Tracking, DrivesAUnicycleOntoItsTargetAndStopsThere) {
  // The commands applied to an ideal unicycle at 20 Hz (a robot's odometry rate): from facing away
  // it turns, drives and settles on the target.
  Eigen::Vector2d p(0.2, 0.3), target(0.5, 0.1);
  double h = M_PI / 2;
  const double dt = 0.05;
  for (int i = 0; i < 400; ++i) {
    const TwistCommand c = TrackTarget(p, h, target, Limits());
    EXPECT_LE(c.v_m_s, Limits().max_speed_m_s + 1e-15);
    EXPECT_LE(std::abs(c.w_rad_s), Limits().max_turn_rad_s + 1e-15);
    EXPECT_GE(c.v_m_s, 0.0);
    h += c.w_rad_s * dt;
    p += c.v_m_s * dt * Eigen::Vector2d(std::cos(h), std::sin(h));
  }
  // Within a centimetre: the speed falls with the distance (distance / horizon), so the last
  // millimetres take long; a step's motion is centimetres.
  EXPECT_LT((p - target).norm(), 0.01);
  const TwistCommand at = TrackTarget(target, 0.3, target, Limits());
  EXPECT_EQ(at.v_m_s, 0.0);
  EXPECT_EQ(at.w_rad_s, 0.0);
}

TEST(Tracking, TurnsOnTheSpotWhenFacingAwayAndRefusesANonFiniteHeading) {
  const TwistCommand c = TrackTarget({0, 0}, 0.0, {-1, 0.01}, Limits());
  EXPECT_EQ(c.v_m_s, 0.0);  // the target is behind: no driving away from it
  EXPECT_DOUBLE_EQ(std::abs(c.w_rad_s), Limits().max_turn_rad_s);
  const TwistCommand n = TrackTarget({0, 0}, NAN, {1, 0}, Limits());
  EXPECT_EQ(n.v_m_s, 0.0);
  EXPECT_EQ(n.w_rad_s, 0.0);
}

TEST(Tracking, YawOfAQuaternion) {
  EXPECT_NEAR(YawOf(0, 0, std::sin(0.4), std::cos(0.4)), 0.8, 1e-12);
  EXPECT_NEAR(YawOf(0, 0, 0, 1), 0.0, 1e-15);
  EXPECT_NEAR(std::abs(YawOf(0, 0, 1, 0)), M_PI, 1e-12);
  EXPECT_TRUE(std::isnan(YawOf(0, 0, 0, 0)));  // not a rotation
  EXPECT_TRUE(std::isnan(YawOf(0, 0, 0.5, 0.5)));
}

}  // namespace
}  // namespace coplan
