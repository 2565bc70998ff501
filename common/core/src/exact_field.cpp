#include "coplan/exact_field.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "coplan/invalid.hpp"

namespace coplan {
namespace {
constexpr double kPi = 3.14159265358979323846;

// sin(m theta) and cos(m theta) for m = 1..n by rotation (rounding grows as m eps: 1e-13 at 1024).
void Harmonics(double theta, int n, double* s, double* c) {
  const double s1 = std::sin(theta), c1 = std::cos(theta);
  double sm = s1, cm = c1;
  for (int m = 0; m < n; ++m) {
    s[m] = sm;
    c[m] = cm;
    const double next_s = sm * c1 + cm * s1;
    cm = cm * c1 - sm * s1;
    sm = next_s;
  }
}

double NarrowestSigma(const ExactFieldOptions& o) {
  double s = 1e300;
  for (const GaussianRelease& r : o.releases)
    if (r.amplitude != 0) s = std::min(s, r.sigma_m);
  for (const ContinuousSource& q : o.sources)
    if (q.rate_per_s != 0) s = std::min(s, q.sigma_m);
  return s;
}

int ModesFor(const ExactFieldOptions& o, double len) {
  const double sigma = NarrowestSigma(o);
  if (!(sigma < 1e300)) return 1;  // nothing released: the field is ambient
  const double tol = o.truncation * std::exp(-o.Peclet());
  const double k_cut = std::sqrt(2.0 * std::log(1.0 / tol)) / sigma;
  const double m = std::ceil(k_cut * len / kPi);
  return static_cast<int>(std::min(m, 1e9));
}

// (2/L) int_0^L exp(-(x - x0)^2 / (2 s^2) - a (x - xc)) sin(k_m x) dx for m = 1..modes: the
// trapezoid rule, spectrally accurate here (the integrand vanishes at both walls with the sine,
// and is smooth; h <= sigma / 8 leaves the aliasing error below exp(-200)).
Eigen::VectorXd SineCoefficients(double len, int modes, double x0, double sigma, double a, double xc) {
  const int n = std::max(4096, static_cast<int>(std::ceil(8.0 * len / sigma)));
  const double h = len / n;
  Eigen::VectorXd out = Eigen::VectorXd::Zero(modes);
  std::vector<double> s(static_cast<size_t>(modes)), c(static_cast<size_t>(modes));
  for (int i = 1; i < n; ++i) {
    const double x = i * h, d = x - x0;
    const double f = std::exp(-d * d / (2.0 * sigma * sigma) - a * (x - xc));
    if (f == 0.0) continue;
    Harmonics(kPi * x / len, modes, s.data(), c.data());
    for (int m = 0; m < modes; ++m) out(m) += f * s[static_cast<size_t>(m)];
  }
  return out * (2.0 * h / len);
}

}  // namespace

double ExactFieldOptions::Peclet() const {
  if (!(diffusivity_m2_s > 0)) return 1e300;
  return (std::abs(vx_m_s) * lx_m + std::abs(vy_m_s) * ly_m) / (2.0 * diffusivity_m2_s);
}

int ExactFieldOptions::ModesX() const { return ModesFor(*this, lx_m); }
int ExactFieldOptions::ModesY() const { return ModesFor(*this, ly_m); }

bool ExactFieldOptions::Applies(std::string* why) const {
  std::ostringstream m;
  if (!(lx_m > 0 && ly_m > 0)) return Invalid(why, "the domain's sides must be > 0");
  if (!(diffusivity_m2_s > 0)) return Invalid(why, "it needs D > 0 (D = 0 has no smoothing series)");
  if (decay_1_s != 0 && ambient != 0)
    return Invalid(why, "with decay it needs ambient 0 (the walls hold the ambient while it decays inside)");
  for (const GaussianRelease& r : releases)
    if (!(r.sigma_m > 0)) return Invalid(why, "a release's sigma must be > 0");
  for (const ContinuousSource& q : sources)
    if (!(q.sigma_m > 0)) return Invalid(why, "a source's sigma must be > 0");
  if (Peclet() > kMaxPeclet) {
    m << "its advection weight spans exp(" << Peclet() << ") across the box, more than exp(" << kMaxPeclet
      << ") (|v| L / 2D: raise D or lower |v|)";
    return Invalid(why, m.str());
  }
  if (ModesX() > kMaxModes || ModesY() > kMaxModes) {
    m << "its narrowest Gaussian (sigma " << NarrowestSigma(*this) << " m) needs " << std::max(ModesX(), ModesY())
      << " sine modes per axis, more than " << kMaxModes;
    return Invalid(why, m.str());
  }
  return true;
}

ExactField::ExactField(const ExactFieldOptions& o) : o_(o) {
  mx_ = std::max(1, o.ModesX());
  my_ = std::max(1, o.ModesY());
  const double d = o.diffusivity_m2_s;
  ax_ = o.vx_m_s / (2 * d);
  ay_ = o.vy_m_s / (2 * d);
  k_ = (o.vx_m_s * o.vx_m_s + o.vy_m_s * o.vy_m_s) / (4 * d) + o.decay_1_s;
  xc_ = o.lx_m / 2;
  yc_ = o.ly_m / 2;
  kx_ = Eigen::VectorXd::LinSpaced(mx_, 1, mx_) * (kPi / o.lx_m);
  ky_ = Eigen::VectorXd::LinSpaced(my_, 1, my_) * (kPi / o.ly_m);
  mu_.resize(mx_, my_);
  for (int n = 0; n < my_; ++n)
    for (int m = 0; m < mx_; ++m) mu_(m, n) = d * (kx_(m) * kx_(m) + ky_(n) * ky_(n)) + k_;
  auto columns = [&](int count, auto&& of, Eigen::MatrixXd* x, Eigen::MatrixXd* y) {
    x->resize(mx_, count);
    y->resize(my_, count);
    for (int i = 0; i < count; ++i) {
      double cx = 0, cy = 0, sigma = 1;
      of(i, &cx, &cy, &sigma);
      x->col(i) = SineCoefficients(o_.lx_m, mx_, cx, sigma, ax_, xc_);
      y->col(i) = SineCoefficients(o_.ly_m, my_, cy, sigma, ay_, yc_);
    }
  };
  columns(
      static_cast<int>(o_.releases.size()),
      [&](int i, double* x, double* y, double* s) {
        const GaussianRelease& r = o_.releases[static_cast<size_t>(i)];
        *x = r.x_m, *y = r.y_m, *s = r.sigma_m;
      },
      &release_x_, &release_y_);
  columns(
      static_cast<int>(o_.sources.size()),
      [&](int i, double* x, double* y, double* s) {
        const ContinuousSource& q = o_.sources[static_cast<size_t>(i)];
        *x = q.x_m, *y = q.y_m, *s = q.sigma_m;
      },
      &source_x_, &source_y_);
  c_ = Eigen::MatrixXd::Zero(mx_, my_);
}

const Eigen::MatrixXd& ExactField::Modes(double t) {
  t = std::max(t, 0.0);
  if (t == cached_t_) return c_;
  c_.setZero();
  const double d = o_.diffusivity_m2_s;
  const Eigen::ArrayXd decay_x = (-d * t * kx_.array().square()).exp();
  const Eigen::ArrayXd decay_y = (-d * t * ky_.array().square()).exp() * std::exp(-k_ * t);
  for (size_t i = 0; i < o_.releases.size(); ++i) {
    const double a = o_.releases[i].amplitude;
    if (a == 0) continue;
    const Eigen::Index c = static_cast<Eigen::Index>(i);
    c_.noalias() +=
        a * (release_x_.col(c).array() * decay_x).matrix() * (release_y_.col(c).array() * decay_y).matrix().transpose();
  }
  for (size_t i = 0; i < o_.sources.size(); ++i) {
    const ContinuousSource& q = o_.sources[i];
    if (q.rate_per_s == 0 || t <= q.t_start_s) continue;
    const double te = std::min(t, q.t_end_s), since_end = t - te, on = te - q.t_start_s;
    const Eigen::Index c = static_cast<Eigen::Index>(i);
    for (int n = 0; n < my_; ++n)
      for (int m = 0; m < mx_; ++m) {
        const double kap = mu_(m, n);
        c_(m, n) += q.rate_per_s * source_x_(m, c) * source_y_(n, c) * std::exp(-kap * since_end) *
                    (-std::expm1(-kap * on)) / kap;
      }
  }
  cached_t_ = t;
  return c_;
}

FieldSample ExactField::Sample(double x, double y, double t) {
  x = std::clamp(x, 0.0, o_.lx_m);
  y = std::clamp(y, 0.0, o_.ly_m);
  const Eigen::MatrixXd& c = Modes(t);
  Eigen::VectorXd sx(mx_), cx(mx_), sy(my_), cy(my_);
  Harmonics(kPi * x / o_.lx_m, mx_, sx.data(), cx.data());
  Harmonics(kPi * y / o_.ly_m, my_, sy.data(), cy.data());
  const Eigen::VectorXd dx = kx_.cwiseProduct(cx), ddx = -kx_.cwiseProduct(kx_).cwiseProduct(sx);
  const Eigen::VectorXd dy = ky_.cwiseProduct(cy), ddy = -ky_.cwiseProduct(ky_).cwiseProduct(sy);
  const Eigen::VectorXd a = c.transpose() * sx, b = c.transpose() * dx, e = c.transpose() * ddx;
  const double w = a.dot(sy), wy = a.dot(dy), wyy = a.dot(ddy), wx = b.dot(sy), wxy = b.dot(dy), wxx = e.dot(sy);
  const double g = std::exp(ax_ * (x - xc_) + ay_ * (y - yc_));
  FieldSample s;
  s.z = o_.ambient + g * w;
  s.zx = g * (ax_ * w + wx);
  s.zy = g * (ay_ * w + wy);
  s.zxx = g * (ax_ * ax_ * w + 2 * ax_ * wx + wxx);
  s.zyy = g * (ay_ * ay_ * w + 2 * ay_ * wy + wyy);
  s.zxy = g * (ax_ * ay_ * w + ax_ * wy + ay_ * wx + wxy);
  return s;
}

void ExactField::SampleGrid(const GridGeometry& g, double t, std::vector<double>* out) {
  const bool same = g.nx == grid_.nx && g.ny == grid_.ny && g.x0 == grid_.x0 && g.y0 == grid_.y0 && g.dx == grid_.dx &&
                    g.dy == grid_.dy;
  if (!same) {
    grid_ = g;
    grid_sx_.resize(g.nx, mx_);
    grid_sy_.resize(my_, g.ny);
    grid_ex_.resize(g.nx);
    grid_ey_.resize(g.ny);
    std::vector<double> s(static_cast<size_t>(std::max(mx_, my_))), c(s.size());
    for (int i = 0; i < g.nx; ++i) {
      const double x = std::clamp(g.x(i), 0.0, o_.lx_m);
      Harmonics(kPi * x / o_.lx_m, mx_, s.data(), c.data());
      for (int m = 0; m < mx_; ++m) grid_sx_(i, m) = s[static_cast<size_t>(m)];
      grid_ex_(i) = std::exp(ax_ * (x - xc_));
    }
    for (int j = 0; j < g.ny; ++j) {
      const double y = std::clamp(g.y(j), 0.0, o_.ly_m);
      Harmonics(kPi * y / o_.ly_m, my_, s.data(), c.data());
      for (int n = 0; n < my_; ++n) grid_sy_(n, j) = s[static_cast<size_t>(n)];
      grid_ey_(j) = std::exp(ay_ * (y - yc_));
    }
  }
  // Column-major (nx x ny): element (i, j) at j nx + i, the grid's row-major order.
  const Eigen::MatrixXd w = grid_sx_ * (Modes(t) * grid_sy_);
  out->resize(static_cast<size_t>(g.size()));
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      (*out)[static_cast<size_t>(j) * g.nx + i] = o_.ambient + grid_ex_(i) * grid_ey_(j) * w(i, j);
}

}  // namespace coplan
