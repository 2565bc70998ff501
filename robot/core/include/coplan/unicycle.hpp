// coplan-robot-sim's robot: a unicycle (position, heading, forward speed) driven toward a goal by
// a proportional heading controller, with forward-speed, acceleration and turn-rate limits; a
// goal takes effect a controller lag after it was received. All times are the mission's
// (scenario) seconds. Pure: no clock, no I/O.
#pragma once
#include <deque>

namespace coplan {

struct UnicycleLimits {
  double max_speed_m_s = 0.1;     // the robot's own limit (a goal's speed limit may be lower)
  double max_accel_m_s2 = 0.2;    // forward acceleration and braking
  double max_turn_rad_s = 2.0;    // turn rate
  double heading_gain_1_s = 4.0;  // turn rate per radian of heading error
  double lag_s = 1.0;             // a goal is acted on this long after it was received
};

struct UnicycleState {
  double x_m = 0, y_m = 0;
  double heading_rad = 0;  // from +x, counter-clockwise
  double speed_m_s = 0;    // forward, >= 0
};

class Unicycle {
 public:
  // Throws std::invalid_argument on a limit that is not positive (lag_s >= 0).
  Unicycle(const UnicycleState& start, const UnicycleLimits& limits);
  // A goal received at time t_s: drive to (x, y) no faster than speed_limit_m_s, from t_s + lag_s.
  // Goals are acted on in the order received; a newer one replaces the one being driven to.
  void Goal(double t_s, double x_m, double y_m, double speed_limit_m_s);
  // A velocity command received at time t_s (a geometry_msgs/Twist: forward speed, turn rate),
  // acted on from t_s + lag_s within the limits (no reverse); it replaces any goal.
  void Command(double t_s, double v_m_s, double w_rad_s);
  // Stop now (a watchdog's: no lag): no goal, no command; the robot brakes at its acceleration limit.
  void Halt();
  // Integrates the motion up to time t_s (no-op when t_s is not after the current time), in
  // sub-steps of at most kMaxDtS.
  void AdvanceTo(double t_s);
  const UnicycleState& state() const { return s_; }
  double time_s() const { return t_s_; }
  static constexpr double kMaxDtS = 0.01;
  // Within this of its goal the robot stops (it does not circle a point it cannot turn onto).
  static constexpr double kArrivedM = 1e-3;

 private:
  struct PendingGoal {
    double at_s, x_m, y_m, speed_m_s;
    bool velocity = false;  // a Command: x_m is its forward speed, y_m its turn rate
  };
  void Integrate(double dt);
  UnicycleState s_;
  UnicycleLimits lim_;
  double t_s_ = 0;
  bool has_goal_ = false;
  PendingGoal goal_{};
  std::deque<PendingGoal> pending_;
};

}  // namespace coplan
