#include "coplan/tracking.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace coplan {

TwistCommand TrackTarget(const Eigen::Vector2d& pos, double heading_rad, const Eigen::Vector2d& target,
                         const TrackingLimits& l) {
  TwistCommand c;
  const Eigen::Vector2d d = target - pos;
  const double dist = d.norm();
  if (!(dist > kArrivedM) || !std::isfinite(heading_rad)) return c;
  const double err = std::remainder(std::atan2(d.y(), d.x()) - heading_rad, 2 * M_PI);
  c.w_rad_s = std::clamp(l.heading_gain_1_s * err, -l.max_turn_rad_s, l.max_turn_rad_s);
  c.v_m_s = std::min(l.max_speed_m_s, dist / l.horizon_s) * std::max(0.0, std::cos(err));
  return c;
}

double YawOf(double qx, double qy, double qz, double qw) {
  const double n = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
  if (!std::isfinite(n) || std::abs(n - 1) > 1e-3) return std::numeric_limits<double>::quiet_NaN();
  return std::atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz));
}

}  // namespace coplan
