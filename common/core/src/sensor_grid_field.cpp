#include "coplan/sensor_grid_field.hpp"

#include "coplan/time_interp.hpp"

#include <algorithm>
#include <cmath>

namespace coplan {

bool SensorGridOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (positions.size() < 3) return fail("a sensor grid needs at least 3 sensors");
  if (frames.size() < 2) return fail("a sensor grid recording needs at least 2 frames");
  for (size_t i = 1; i < frames.size(); ++i)
    if (!(frames[i].t_s > frames[i - 1].t_s)) return fail("frame times must increase (frame " + std::to_string(i) + ")");
  for (const auto& f : frames)
    if (f.excess.size() != positions.size()) return fail("every frame needs one value per sensor");
  if (!(smoothing >= 0)) return fail("smoothing must be >= 0");
  return true;
}

SensorGridField::SensorGridField(const SensorGridOptions& o) : o_(o) {
  const size_t n = o.positions.size();
  Eigen::Vector2d lo = o.positions[0], hi = o.positions[0];
  for (const auto& p : o.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  center_ = 0.5 * (lo + hi);
  scale_ = std::max(0.5 * (hi - lo).maxCoeff(), 1e-9);
  for (const auto& p : o.positions) u_.push_back((p - center_) / scale_);
  // Kernel system [K + s I, P; P', 0] [w; a] = [f; 0], factored once (the sensors do not move).
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n + 3), static_cast<Eigen::Index>(n + 3));
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) {
      const double r = (u_[i] - u_[j]).norm();
      A(i, j) = r * r * r;
    }
    A(i, i) += o.smoothing;
    A(i, n) = A(n, i) = 1.0;
    A(i, n + 1) = A(n + 1, i) = u_[i].x();
    A(i, n + 2) = A(n + 2, i) = u_[i].y();
  }
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(A);
  for (const auto& f : o.frames) {
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n + 3));
    for (size_t i = 0; i < n; ++i) rhs(i) = f.excess[i];
    coef_.push_back(lu.solve(rhs));
    times_.push_back(f.t_s);
  }
}

FieldSample SensorGridField::SampleFrame(size_t f, double x, double y) const {
  const Eigen::VectorXd& c = coef_[f];
  const size_t n = u_.size();
  const Eigen::Vector2d u((x - center_.x()) / scale_, (y - center_.y()) / scale_);
  FieldSample s;
  s.z = c(n) + c(n + 1) * u.x() + c(n + 2) * u.y();
  double zx = c(n + 1), zy = c(n + 2), zxx = 0, zxy = 0, zyy = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d d = u - u_[i];
    const double r = d.norm();
    const double w = c(i);
    s.z += w * r * r * r;
    // grad r^3 = 3 r d;  Hessian r^3 = 3 (r I + d d' / r)  (continuous: C2 at r = 0).
    zx += w * 3.0 * r * d.x();
    zy += w * 3.0 * r * d.y();
    if (r > 0) {
      zxx += w * 3.0 * (r + d.x() * d.x() / r);
      zyy += w * 3.0 * (r + d.y() * d.y() / r);
      zxy += w * 3.0 * d.x() * d.y() / r;
    }
  }
  s.zx = zx / scale_;
  s.zy = zy / scale_;
  s.zxx = zxx / (scale_ * scale_);
  s.zxy = zxy / (scale_ * scale_);
  s.zyy = zyy / (scale_ * scale_);
  return s;
}

FieldSample SensorGridField::Sample(double x, double y, double t) {
  return HermiteInTime(times_, t, [&](size_t n) { return SampleFrame(n, x, y); });
}

}  // namespace coplan
