#include "coplan/unicycle.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace coplan {

namespace {
double WrapAngle(double a) { return std::remainder(a, 2 * M_PI); }
}  // namespace

Unicycle::Unicycle(const UnicycleState& start, const UnicycleLimits& limits) : s_(start), lim_(limits) {
  if (!(lim_.max_speed_m_s > 0) || !(lim_.max_accel_m_s2 > 0) || !(lim_.max_turn_rad_s > 0) ||
      !(lim_.heading_gain_1_s > 0))
    throw std::invalid_argument("unicycle: speed, acceleration, turn-rate limits and heading gain must be > 0");
  if (!(lim_.lag_s >= 0)) throw std::invalid_argument("unicycle: lag_s must be >= 0");
}

void Unicycle::Goal(double t_s, double x_m, double y_m, double speed_limit_m_s) {
  pending_.push_back({t_s + lim_.lag_s, x_m, y_m, std::min(std::max(0.0, speed_limit_m_s), lim_.max_speed_m_s)});
}

void Unicycle::Command(double t_s, double v_m_s, double w_rad_s) {
  pending_.push_back({t_s + lim_.lag_s, std::clamp(v_m_s, 0.0, lim_.max_speed_m_s),
                      std::clamp(w_rad_s, -lim_.max_turn_rad_s, lim_.max_turn_rad_s), 0.0, true});
}

void Unicycle::Halt() {
  pending_.clear();
  has_goal_ = false;
}

void Unicycle::AdvanceTo(double t_s) {
  while (t_s_ < t_s) {
    // The next goal due before t_s splits the interval: it is acted on from its own instant.
    double until = t_s;
    if (!pending_.empty() && pending_.front().at_s <= t_s) until = std::max(t_s_, pending_.front().at_s);
    while (t_s_ < until) {
      const double dt = std::min(kMaxDtS, until - t_s_);
      Integrate(dt);
      t_s_ += dt;
    }
    while (!pending_.empty() && pending_.front().at_s <= t_s_) {
      goal_ = pending_.front();
      pending_.pop_front();
      has_goal_ = true;
    }
  }
}

void Unicycle::Integrate(double dt) {
  double want_speed = 0, turn = 0;
  if (has_goal_ && goal_.velocity) {
    want_speed = goal_.x_m;
    turn = goal_.y_m;
  } else if (has_goal_) {
    const double dx = goal_.x_m - s_.x_m, dy = goal_.y_m - s_.y_m, dist = std::hypot(dx, dy);
    if (dist > kArrivedM) {
      const double err = WrapAngle(std::atan2(dy, dx) - s_.heading_rad);
      turn = std::clamp(lim_.heading_gain_1_s * err, -lim_.max_turn_rad_s, lim_.max_turn_rad_s);
      // Slow down to stop at the goal (v^2 = 2 a d), and not drive away while facing off it.
      want_speed = std::min({goal_.speed_m_s, std::sqrt(2 * lim_.max_accel_m_s2 * dist), dist / dt}) *
                   std::max(0.0, std::cos(err));
    }
  }
  const double dv = std::clamp(want_speed - s_.speed_m_s, -lim_.max_accel_m_s2 * dt, lim_.max_accel_m_s2 * dt);
  s_.speed_m_s = std::max(0.0, s_.speed_m_s + dv);
  s_.heading_rad = WrapAngle(s_.heading_rad + turn * dt);
  s_.x_m += s_.speed_m_s * std::cos(s_.heading_rad) * dt;
  s_.y_m += s_.speed_m_s * std::sin(s_.heading_rad) * dt;
}

}  // namespace coplan
