// agent.motion = ros2_twist: the agent steers its robot itself, a unicycle tracking controller
// from the robot's odometry to the step's target, sent as geometry_msgs/Twist at the pose rate.
// Speeds are in m/s of mission time (the wall clock when runtime.rate = 1 / time.ts_s, as on a real
// robot). Pure: no clock, no I/O.
#pragma once
#include <Eigen/Core>

namespace coplan {

struct TrackingLimits {
  double max_speed_m_s = 0.05;    // agent.speed_m_s
  double max_turn_rad_s = 1.0;    // agent.ros2.max_turn_rad_s
  double heading_gain_1_s = 2.0;  // agent.ros2.heading_gain_1_s
  double horizon_s = 1.0;         // reach the target in this long (a step): speed <= distance / horizon
};

struct TwistCommand {
  double v_m_s = 0;    // forward
  double w_rad_s = 0;  // counter-clockwise
};

// Turn toward the target (gain x heading error, within the turn limit) and drive at the speed that
// reaches it within the horizon, no faster than the limit, less by the cosine of the heading error
// (none while facing away); zero within kArrivedM of it.
TwistCommand TrackTarget(const Eigen::Vector2d& pos, double heading_rad, const Eigen::Vector2d& target,
                         const TrackingLimits& limits);
constexpr double kArrivedM = 1e-3;

// The heading (rotation about z) of a unit quaternion; NaN for one that is not of unit length
// within 1e-3 or not finite.
double YawOf(double qx, double qy, double qz, double qw);

}  // namespace coplan
