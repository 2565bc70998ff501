#include "coplan/sensor_grid_field.hpp"

#include <algorithm>
#include <cmath>

#include "coplan/invalid.hpp"
#include "coplan/time_interp.hpp"

namespace coplan {
namespace {

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Convex hull (Andrew's monotone chain), counter-clockwise, collinear points dropped.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && Cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && Cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

// A sample clamped to [0, hi]: where clamped, the constant's derivatives (zero).
FieldSample Clamped(const FieldSample& s, double hi) {
  if (s.z >= 0 && s.z <= hi) return s;
  FieldSample c;
  c.z = s.z > hi ? hi : 0.0;
  return c;
}

}  // namespace

bool SensorGridOptions::IsValid(std::string* error) const {
  if (positions.size() < 3) return Invalid(error, "a sensor grid needs at least 3 sensors");
  if (frames.size() < 2) return Invalid(error, "a sensor grid recording needs at least 2 frames");
  for (size_t i = 1; i < frames.size(); ++i)
    if (!(frames[i].t_s > frames[i - 1].t_s))
      return Invalid(error, "frame times must increase (frame " + std::to_string(i) + ")");
  for (const auto& f : frames) {
    if (f.excess.size() != positions.size()) return Invalid(error, "every frame needs one value per sensor");
    if (f.held_out.size() != holdout_positions.size())
      return Invalid(error, "every frame needs one value per held-out sensor");
    for (double v : f.excess)
      if (!(v >= 0) || !std::isfinite(v)) return Invalid(error, "excess readings must be finite and >= 0");
  }
  if (!(smoothing >= 0)) return Invalid(error, "smoothing must be >= 0");
  if (ConvexHull(positions).size() < 3) return Invalid(error, "the sensors are collinear: their hull has no area");
  return true;
}

SensorGridField::SensorGridField(const SensorGridOptions& o) : o_(o), hull_(ConvexHull(o.positions)) {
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
    frame_max_.push_back(*std::max_element(f.excess.begin(), f.excess.end()));
  }
}

FieldSample SensorGridField::Interpolant(size_t f, double x, double y) const {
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

FieldSample SensorGridField::SampleFrame(size_t f, double x, double y) const {
  return Clamped(Interpolant(f, x, y), frame_max_[f]);
}

FieldSample SensorGridField::Sample(double x, double y, double t) { return At(x, y, t); }

FieldSample SensorGridField::At(double x, double y, double t) const {
  // Hermite in time between the unclamped interpolants, then one clamp to the largest reading
  // of the frames it mixes (the bracketing pair and their neighbours).
  const size_t m = times_.size();
  const size_t n =
      t <= times_.front()
          ? 0
          : std::min(static_cast<size_t>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) - 1,
                     m - 1);
  double hi = 0;
  for (size_t i = n > 0 ? n - 1 : 0; i <= std::min(n + 2, m - 1); ++i) hi = std::max(hi, frame_max_[i]);
  return Clamped(HermiteInTime(times_, t, [&](size_t k) { return Interpolant(k, x, y); }), hi);
}

bool SensorGridField::InsideHull(double x, double y) const {
  const Eigen::Vector2d p(x, y);
  for (size_t i = 0; i < hull_.size(); ++i)
    if (Cross(hull_[i], hull_[(i + 1) % hull_.size()], p) < 0) return false;
  return true;
}

std::vector<FieldSource::HeldOutReading> SensorGridField::HeldOut(double t) const {
  std::vector<HeldOutReading> out;
  if (o_.holdout_positions.empty()) return out;
  // The recorded value linear in time between frames (held constant outside the recording).
  const size_t m = times_.size();
  size_t a = 0, b = 0;
  double u = 0;
  if (t >= times_.back()) {
    a = b = m - 1;
  } else if (t > times_.front()) {
    b = static_cast<size_t>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin());
    a = b - 1;
    u = (t - times_[a]) / (times_[b] - times_[a]);
  }
  for (size_t h = 0; h < o_.holdout_positions.size(); ++h) {
    HeldOutReading r;
    r.x = o_.holdout_positions[h].x();
    r.y = o_.holdout_positions[h].y();
    r.recorded = (1 - u) * o_.frames[a].held_out[h] + u * o_.frames[b].held_out[h];
    r.reconstruction = At(r.x, r.y, t).z;
    out.push_back(r);
  }
  return out;
}

SensorGridOptions WithoutSensor(const SensorGridOptions& o, size_t s) {
  SensorGridOptions k;
  k.smoothing = o.smoothing;
  for (size_t i = 0; i < o.positions.size(); ++i)
    if (i != s) k.positions.push_back(o.positions[i]);
  for (const auto& f : o.frames) {
    SensorFrame g;
    g.t_s = f.t_s;
    for (size_t i = 0; i < o.positions.size(); ++i)
      if (i != s) g.excess.push_back(f.excess[i]);
    k.frames.push_back(std::move(g));
  }
  return k;
}

std::vector<std::vector<double>> LeaveOneOutErrors(const SensorGridOptions& o) {
  std::vector<std::vector<double>> err(o.positions.size(), std::vector<double>(o.frames.size()));
  for (size_t s = 0; s < o.positions.size(); ++s) {
    const SensorGridField field(WithoutSensor(o, s));
    for (size_t f = 0; f < o.frames.size(); ++f)
      err[s][f] = field.SampleFrame(f, o.positions[s].x(), o.positions[s].y()).z - o.frames[f].excess[s];
  }
  return err;
}

}  // namespace coplan
