#include "coplan/source_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <Eigen/Cholesky>

#include "coplan/invalid.hpp"
#include "coplan/levenberg_marquardt.hpp"

namespace coplan {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kMinAmplitude = 1e-6, kMaxAmplitude = 1e12;  // units
constexpr double kMinSigmaM = 0.02;                           // m: below the map's resolution
constexpr double kLeakPeakPerRate = 10.0;                     // s: a leak's peak excess over its rate (prior)
// A reading this many noise sigmas above ambient has seen the plume; a leak's second start guess is
// kLeakStartLead s before the first such reading (the plume takes that long to reach a sensor).
constexpr double kSeenSigmas = 5.0, kLeakStartLead = 30.0;
// A switching leak's pause guesses, as shares of the time since its start: early, mid, late.
constexpr std::pair<double, double> kPauseStarts[] = {{0.2, 0.45}, {0.35, 0.6}, {0.5, 0.75}};
// A reading's squared normalised prediction error counts at most this much in the running mean
// (one wild reading cannot condemn a model alone).
constexpr double kPredictiveCap = 100.0;
constexpr double kMinD = 1e-5, kMaxD = 0.05;  // m^2/s: the ensemble's box
constexpr double kMaxTheta = 0.05;            // m/s for v (the ensemble's box), 1/s for k
// |a| L beyond this overflows exp(a . (r - rc)) long before it means anything physical: the
// cell Peclet number of such a plume is far outside what a point-sensor formation resolves.
constexpr double kMaxPeclet = 300.0;

// Forward-difference steps per parameter kind: logs and positions in natural units, a leak's
// start in seconds, theta terms (m/s, 1/s, of order 1e-3) finer.
constexpr double kStepRelease = 1e-6, kStepStart = 1e-3, kStepTheta = 1e-8;
}  // namespace

double SourceEstimator::DiffStep(int j) const { return j < 4 ? kStepRelease : j < lead() ? kStepStart : kStepTheta; }

bool SourceOptions::IsValid(std::string* error) const {
  std::string e;
  if (!domain.IsValid(&e)) return Invalid(error, "domain: " + e);
  if (!(ts_s > 0) || !std::isfinite(ts_s)) return Invalid(error, "ts must be > 0");
  if (!std::isfinite(ambient)) return Invalid(error, "ambient must be finite");
  bool lap = false;
  for (size_t i = 0; i < terms.size(); ++i) {
    const Term t = terms[i];
    if (t != Term::kLap && t != Term::kZx && t != Term::kZy && t != Term::kZ)
      return Invalid(error, "term '" + TermName(t) + "' is not supported (supported: lap, z_x, z_y, z)");
    for (size_t j = 0; j < i; ++j)
      if (terms[j] == t) return Invalid(error, "term '" + TermName(t) + "' is repeated");
    lap = lap || t == Term::kLap;
  }
  if (!lap) return Invalid(error, "the release model needs the term lap (a release spreads)");
  if (modes < 4 || modes > 1024) return Invalid(error, "modes must be in [4, 1024]");
  if (quadrature < 16 || quadrature > 1 << 16 || quadrature % 2 != 0)
    return Invalid(error, "quadrature must be even, in [16, 65536]");
  if (!(d_initial_m2_s >= kMinD && d_initial_m2_s <= kMaxD))
    return Invalid(error, "d_initial_m2_s must be in [1e-5, 0.05]");
  if (!(sigma_initial_m >= kMinSigmaM) || !std::isfinite(sigma_initial_m))
    return Invalid(error, "sigma_initial_m must be >= 0.02");
  if (min_readings < 8) return Invalid(error, "min_readings must be >= 8");
  if (starts_per_axis < 1 || starts_per_axis > 64) return Invalid(error, "starts_per_axis must be in [1, 64]");
  if (starts_polished < 1 || starts_polished > starts_per_axis * starts_per_axis)
    return Invalid(error, "starts_polished must be in [1, starts_per_axis^2]");
  if (iterations_per_step < 1 || iterations_per_step > 100)
    return Invalid(error, "iterations_per_step must be in [1, 100] (the covariance needs a Jacobian)");
  if (iterations_restart < 1 || iterations_restart > 1000)
    return Invalid(error, "iterations_restart must be in [1, 1000]");
  if (polish_per_step < 1 || polish_per_step > iterations_restart)
    return Invalid(error, "polish_per_step must be in [1, iterations_restart]");
  if (restart_at_once_readings < 0) return Invalid(error, "restart_at_once_readings must be >= 0");
  if (max_readings < min_readings) return Invalid(error, "max_readings must be >= min_readings");
  if (!(misfit_chi2 > 0) || !std::isfinite(misfit_chi2)) return Invalid(error, "misfit_chi2 must be > 0");
  for (double sd :
       {amplitude_log_prior_std, sigma_log_prior_std, d_log_prior_std, v_prior_std_m_s, decay_prior_std_1_s})
    if (!(sd > 0) || !std::isfinite(sd)) return Invalid(error, "the prior sds must be > 0");
  return true;
}

SourceEstimator::SourceEstimator(const SourceOptions& o) : o_(o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("source model: " + why);
  const GridGeometry& g = o.domain;
  lx_ = (g.nx - 1) * g.dx;
  ly_ = (g.ny - 1) * g.dy;
  xc_ = g.x0 + 0.5 * lx_;
  yc_ = g.y0 + 0.5 * ly_;
  // Simpson weights (with the 2 / L of the sine coefficients) and the sines at the nodes.
  auto quad = [&](double len, Eigen::MatrixXd* s, Eigen::VectorXd* w) {
    const int q = o_.quadrature;
    const double h = len / q;
    w->resize(q + 1);
    s->resize(o_.modes, q + 1);
    std::vector<double> basis(static_cast<size_t>(o_.modes));
    for (int i = 0; i <= q; ++i) {
      const double c = (i == 0 || i == q) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      (*w)(i) = 2.0 / len * c * h / 3.0;
      SineBasis(kPi / len, i * h, basis.data());
      for (int n = 0; n < o_.modes; ++n) (*s)(n, i) = basis[static_cast<size_t>(n)];
    }
  };
  quad(lx_, &quad_sin_x_, &quad_w_x_);
  quad(ly_, &quad_sin_y_, &quad_w_y_);
  Eigen::Vector4d rel(1.0, xc_, yc_, o.sigma_initial_m);
  ThetaVec th(static_cast<Eigen::Index>(o.terms.size()));
  for (size_t i = 0; i < o.terms.size(); ++i)
    th(static_cast<Eigen::Index>(i)) = o.terms[i] == Term::kLap ? o.d_initial_m2_s : 0.0;
  u_ = ToParameters(rel, th);
  initial_u_ = u_;
  // Weak priors (pseudo-readings) on amplitude, width and theta, none on the position: an early
  // fit to a few readings is ill-posed and ran away without them (v to the box's edge, the plume
  // swept out of the domain, where the gradient vanishes: 4 of 24 advection draws lost). Against
  // a whole run's readings their pull is negligible: (std / prior sd)^2 ~ 1e-3.
  prior_mean_ = u_;
  prior_inv_sd_ = Eigen::VectorXd::Zero(parameters());
  prior_inv_sd_(3) = 1.0 / o.sigma_log_prior_std;
  prior_inv_sd_(0) = 1.0 / o.amplitude_log_prior_std;  // its mean follows the readings (Analyse)
  for (size_t i = 0; i < o.terms.size(); ++i) {
    const Term t = o.terms[i];
    prior_inv_sd_(lead() + static_cast<Eigen::Index>(i)) = 1.0 / (t == Term::kLap ? o.d_log_prior_std
                                                                  : t == Term::kZ ? o.decay_prior_std_1_s
                                                                                  : o.v_prior_std_m_s);
  }
  shape_ = Prepare(u_);
  next_restart_ = o.min_readings;
  status_.chi2_per_reading = std::numeric_limits<double>::quiet_NaN();
}

Eigen::VectorXd SourceEstimator::ToParameters(const Eigen::Vector4d& release, const ThetaVec& theta, double t0) const {
  Eigen::VectorXd u(parameters());
  u(0) = std::log(release(0));
  u(1) = release(1);
  u(2) = release(2);
  u(3) = std::log(release(3));
  if (leaky()) u(4) = t0;
  if (o_.shape == SourceShape::kSwitchingLeak) u(5) = u(6) = t0;  // no pause yet: the leak itself
  for (size_t i = 0; i < o_.terms.size(); ++i) {
    const Eigen::Index j = static_cast<Eigen::Index>(i);
    u(lead() + j) = o_.terms[i] == Term::kLap ? std::log(theta(j)) : theta(j);
  }
  return u;
}

void SourceEstimator::SineBasis(double kappa, double p, double* out) const {
  const double th = kappa * p, c2 = 2.0 * std::cos(th);
  double prev = 0.0, cur = std::sin(th);
  for (int n = 0; n < o_.modes; ++n) {
    out[n] = cur;
    const double next = c2 * cur - prev;
    prev = cur;
    cur = next;
  }
}

SourceEstimator::Shape SourceEstimator::Prepare(const Eigen::VectorXd& u) const {
  Shape s;
  if (!u.allFinite()) return s;
  double vx = 0, vy = 0, k = 0;
  s.d = o_.d_initial_m2_s;
  for (size_t i = 0; i < o_.terms.size(); ++i) {
    const double v = u(lead() + static_cast<Eigen::Index>(i));
    switch (o_.terms[i]) {
      case Term::kLap:
        s.d = std::exp(v);
        break;
      case Term::kZx:
        vx = -v;
        break;
      case Term::kZy:
        vy = -v;
        break;
      default:
        k = v;
        break;
    }
  }
  s.amplitude = std::exp(u(0));
  s.ax = vx / (2 * s.d);
  s.ay = vy / (2 * s.d);
  if (std::abs(s.ax) * lx_ > kMaxPeclet || std::abs(s.ay) * ly_ > kMaxPeclet) return s;
  s.rate = k - (vx * vx + vy * vy) / (4 * s.d);
  const double x0 = u(1), y0 = u(2), sig = std::exp(u(3)), inv2s2 = 1.0 / (2 * sig * sig);
  auto coeffs = [&](double origin, double len, double r0, double a, double rc, const Eigen::MatrixXd& sines,
                    const Eigen::VectorXd& w, Eigen::VectorXd* b) {
    const int q = o_.quadrature;
    Eigen::VectorXd f(q + 1);
    for (int i = 0; i <= q; ++i) {
      const double p = origin + len * i / q;
      f(i) = w(i) * std::exp(-(p - r0) * (p - r0) * inv2s2 - a * (p - rc));
    }
    *b = sines * f;
  };
  const GridGeometry& g = o_.domain;
  coeffs(g.x0, lx_, x0, s.ax, xc_, quad_sin_x_, quad_w_x_, &s.bx);
  coeffs(g.y0, ly_, y0, s.ay, yc_, quad_sin_y_, quad_w_y_, &s.by);
  s.ok = s.bx.allFinite() && s.by.allFinite() && std::isfinite(s.rate);
  if (leaky()) {
    s.t0 = u(4);
    s.t1 = s.t2 = s.t0;
    if (o_.shape == SourceShape::kSwitchingLeak) {
      s.t1 = u(5);
      s.t2 = u(6);
    }
    const int m = o_.modes;
    s.inv_kap.resize(m, m);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) {
        const double kx = (i + 1) * kPi / lx_, ky = (j + 1) * kPi / ly_;
        s.inv_kap(i, j) = 1.0 / (s.d * (kx * kx + ky * ky) - s.rate);
      }
    s.ok = s.ok && s.inv_kap.allFinite();
  }
  return s;
}

namespace {
// Coefficients at time t: b_n e^{-D (n kappa)^2 t}, the decay by the recurrence q^(n^2).
void Decayed(const Eigen::VectorXd& b, double d, double kappa, double t, double* out) {
  const double q = std::exp(-d * kappa * kappa * t), q2 = q * q;
  double e = q, r = q * q2;  // e = q^(n^2), r = q^(2n+1)
  for (Eigen::Index n = 0; n < b.size(); ++n) {
    out[n] = b(n) * e;
    e *= r;
    r *= q2;
  }
}

double Dot(const double* a, const double* b, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}
}  // namespace

void SourceEstimator::LeakModes(const Shape& s, double t, Eigen::MatrixXd* g) const {
  const int m = o_.modes;
  g->setZero(m, m);
  // On over [t0, t1) and from t2 on (a leak: t1 = t2 = t0, on from t0): each window [a, b)
  // contributes (e^-kap (t - min(t, b)) - e^-kap (t - a)) / kap once t > a.
  Eigen::VectorXd ex(m), ey(m), fx(m), fy(m), ones = Eigen::VectorXd::Ones(m);
  const double windows[2][2] = {{s.t0, s.t1}, {s.t2, std::numeric_limits<double>::infinity()}};
  for (const auto& w : windows) {
    if (!(t > w[0]) || !(w[1] > w[0])) continue;
    const double on = t - w[0], off = t - std::min(t, w[1]);  // time since it began, since it ended
    Decayed(ones, s.d, kPi / lx_, on, ex.data());
    Decayed(ones, s.d, kPi / ly_, on, ey.data());
    Decayed(ones, s.d, kPi / lx_, off, fx.data());
    Decayed(ones, s.d, kPi / ly_, off, fy.data());
    const double e_on = std::exp(s.rate * on), e_off = std::exp(s.rate * off);
    for (int jj = 0; jj < m; ++jj)
      for (int ii = 0; ii < m; ++ii) (*g)(ii, jj) += e_off * fx(ii) * fy(jj) - e_on * ex(ii) * ey(jj);
  }
  for (int jj = 0; jj < m; ++jj)
    for (int ii = 0; ii < m; ++ii) (*g)(ii, jj) *= s.bx(ii) * s.by(jj) * s.inv_kap(ii, jj);
}

double SourceEstimator::OnTime(double a, double b) const {
  if (!leaky() || !status_.fitted) return 0;
  const double t0 = u_(4), t1 = o_.shape == SourceShape::kSwitchingLeak ? u_(5) : t0,
               t2 = o_.shape == SourceShape::kSwitchingLeak ? u_(6) : t0;
  auto overlap = [&](double lo, double hi) { return std::max(0.0, std::min(b, hi) - std::max(a, lo)); };
  return overlap(t0, t1) + overlap(t2, std::numeric_limits<double>::infinity());
}

double SourceEstimator::Value(const Shape& s, double x, double y, double t) const {
  if (!s.ok) return std::numeric_limits<double>::quiet_NaN();
  const int m = o_.modes;
  std::vector<double> cx(static_cast<size_t>(m)), cy(cx), sx(cx), sy(cx);
  if (leaky()) {
    Eigen::MatrixXd g;
    LeakModes(s, t, &g);
    SineBasis(kPi / lx_, x - o_.domain.x0, sx.data());
    SineBasis(kPi / ly_, y - o_.domain.y0, sy.data());
    const Eigen::Map<const Eigen::VectorXd> bx(sx.data(), m), by(sy.data(), m);
    return s.amplitude * std::exp(s.ax * (x - xc_) + s.ay * (y - yc_)) * bx.dot(g * by);
  }
  Decayed(s.bx, s.d, kPi / lx_, t, cx.data());
  Decayed(s.by, s.d, kPi / ly_, t, cy.data());
  SineBasis(kPi / lx_, x - o_.domain.x0, sx.data());
  SineBasis(kPi / ly_, y - o_.domain.y0, sy.data());
  return s.amplitude * std::exp(s.rate * t + s.ax * (x - xc_) + s.ay * (y - yc_)) * Dot(cx.data(), sx.data(), m) *
         Dot(cy.data(), sy.data(), m);
}

double SourceEstimator::Excess(const Eigen::VectorXd& u, double x, double y, double t) const {
  return Value(Prepare(u), x, y, t);
}

void SourceEstimator::Residuals(const std::vector<Eigen::VectorXd>& us, Eigen::MatrixXd* r) const {
  using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int m = o_.modes, ns = static_cast<int>(us.size());
  const size_t n = readings_.size();
  std::vector<Shape> sh;
  for (const auto& u : us) sh.push_back(Prepare(u));
  const Eigen::Index rows = static_cast<Eigen::Index>(n);
  r->resize(rows + parameters(), ns);
  for (int s = 0; s < ns; ++s)
    r->col(s).tail(parameters()) = (us[static_cast<size_t>(s)] - prior_mean_).cwiseProduct(prior_inv_sd_);
  if (leaky()) {
    LeakResiduals(sh, r);
    return;
  }
  RowMat cx = RowMat::Zero(ns, m), cy = RowMat::Zero(ns, m);  // the u's decayed coefficients, one row each
  Eigen::VectorXd scale = Eigen::VectorXd::Zero(ns), ax(ns), ay(ns), wx(ns), wy(ns);
  for (int s = 0; s < ns; ++s) {
    ax(s) = sh[static_cast<size_t>(s)].ax;
    ay(s) = sh[static_cast<size_t>(s)].ay;
  }
  Eigen::VectorXd sx(m), sy(m);
  int step = -1;
  for (size_t i = 0; i < n; ++i) {
    const Stored& rd = readings_[i];
    if (rd.step != step) {  // readings are stored in step order: the decays once per step
      step = rd.step;
      const double t = step * o_.ts_s;
      for (int s = 0; s < ns; ++s) {
        const Shape& q = sh[static_cast<size_t>(s)];
        if (!q.ok) continue;
        Decayed(q.bx, q.d, kPi / lx_, t, cx.row(s).data());
        Decayed(q.by, q.d, kPi / ly_, t, cy.row(s).data());
        scale(s) = q.amplitude * std::exp(q.rate * t);
      }
    }
    const double* bx = Basis(i, 0, sx.data());
    const double* by = Basis(i, 1, sy.data());
    wx.noalias() = cx * Eigen::Map<const Eigen::VectorXd>(bx, m);
    wy.noalias() = cy * Eigen::Map<const Eigen::VectorXd>(by, m);
    const double y = rd.value - o_.ambient;
    for (int s = 0; s < ns; ++s) {
      if (!sh[static_cast<size_t>(s)].ok) {
        (*r)(static_cast<Eigen::Index>(i), s) = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      const double c = scale(s) * std::exp(ax(s) * (rd.x - xc_) + ay(s) * (rd.y - yc_)) * wx(s) * wy(s);
      (*r)(static_cast<Eigen::Index>(i), s) = (y - c) * rd.inv_sigma;
    }
  }
}

void SourceEstimator::LeakResiduals(const std::vector<Shape>& sh, Eigen::MatrixXd* r) const {
  const int m = o_.modes;
  std::vector<Eigen::MatrixXd> g(sh.size());
  Eigen::VectorXd sx(m), sy(m);
  int step = -1;
  for (size_t i = 0; i < readings_.size(); ++i) {
    const Stored& rd = readings_[i];
    if (rd.step != step) {  // the modes once per step and u
      step = rd.step;
      for (size_t s = 0; s < sh.size(); ++s)
        if (sh[s].ok) LeakModes(sh[s], step * o_.ts_s, &g[s]);
    }
    const Eigen::Map<const Eigen::VectorXd> bx(Basis(i, 0, sx.data()), m), by(Basis(i, 1, sy.data()), m);
    const double y = rd.value - o_.ambient;
    for (size_t s = 0; s < sh.size(); ++s) {
      const Shape& q = sh[s];
      const double c = q.ok ? q.amplitude * std::exp(q.ax * (rd.x - xc_) + q.ay * (rd.y - yc_)) * bx.dot(g[s] * by)
                            : std::numeric_limits<double>::quiet_NaN();
      (*r)(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(s)) = (y - c) * rd.inv_sigma;
    }
  }
}

const double* SourceEstimator::Basis(size_t i, int axis, double* scratch) const {
  const int m = o_.modes;
  if (i < cached_) return &basis_[(2 * i + static_cast<size_t>(axis)) * static_cast<size_t>(m)];
  const Stored& rd = readings_[i];
  if (axis == 0) SineBasis(kPi / lx_, rd.x - o_.domain.x0, scratch);
  else SineBasis(kPi / ly_, rd.y - o_.domain.y0, scratch);
  return scratch;
}

double SourceEstimator::Ssr(const Eigen::VectorXd& u) const {
  return LevenbergMarquardt::Ssr(
      [this](const std::vector<Eigen::VectorXd>& us, Eigen::MatrixXd* r) { Residuals(us, r); }, u);
}

Eigen::VectorXd SourceEstimator::Clamp(Eigen::VectorXd u) const {
  const GridGeometry& g = o_.domain;
  auto clamp = [](double v, double lo, double hi) { return std::min(std::max(v, lo), hi); };
  u(0) = clamp(u(0), std::log(kMinAmplitude), std::log(kMaxAmplitude));
  u(1) = clamp(u(1), g.x0, g.x0 + lx_);
  u(2) = clamp(u(2), g.y0, g.y0 + ly_);
  u(3) = clamp(u(3), std::log(kMinSigmaM), std::log(std::max(lx_, ly_)));
  if (leaky()) u(4) = clamp(u(4), 0.0, step_ * o_.ts_s);
  if (o_.shape == SourceShape::kSwitchingLeak) {  // t0 <= t1 <= t2 <= now
    u(5) = clamp(u(5), u(4), step_ * o_.ts_s);
    u(6) = clamp(u(6), u(5), step_ * o_.ts_s);
  }
  for (size_t i = 0; i < o_.terms.size(); ++i) {
    double& v = u(lead() + static_cast<Eigen::Index>(i));
    v = o_.terms[i] == Term::kLap ? clamp(v, std::log(kMinD), std::log(kMaxD)) : clamp(v, -kMaxTheta, kMaxTheta);
  }
  return u;
}

double SourceEstimator::Iterate(Eigen::VectorXd* u, double* lambda, Eigen::MatrixXd* jtj) const {
  const LevenbergMarquardt lm;
  return lm
      .Iterate([this](const std::vector<Eigen::VectorXd>& us, Eigen::MatrixXd* r) { Residuals(us, r); },
               [this](const Eigen::VectorXd& v) { return Clamp(v); }, [this](int j) { return DiffStep(j); }, u, lambda,
               jtj)
      .ssr;
}

std::vector<Eigen::VectorXd> SourceEstimator::RankedStarts() const {
  const GridGeometry& g = o_.domain;
  const int n = o_.starts_per_axis;
  // Candidates: release positions on a grid, amplitude 1 here and fitted linearly below; the grid
  // twice once a fit exists: with its theta and width, and with the first guess's (a fit that ran
  // off cannot pull every start after it).
  // A leak's start: from the beginning, and shortly before the first reading well above the noise.
  std::vector<double> starts = {0.0};
  if (leaky() && first_seen_step_ >= 0) starts.push_back(std::max(0.0, first_seen_step_ * o_.ts_s - kLeakStartLead));
  std::vector<Eigen::VectorXd> us;
  for (const Eigen::VectorXd* base : {&initial_u_, &u_}) {
    if (base == &u_ && !status_.fitted) break;
    for (double t0 : starts)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          Eigen::VectorXd u = *base;
          u(0) = 0.0;
          u(1) = g.x0 + lx_ * (i + 0.5) / n;
          u(2) = g.y0 + ly_ * (j + 0.5) / n;
          if (leaky()) u(4) = t0;
          if (o_.shape == SourceShape::kSwitchingLeak) {
            for (const auto& [a, b] : kPauseStarts) {  // a pause over a share of the time since t0
              u(5) = t0 + a * (step_ * o_.ts_s - t0);
              u(6) = t0 + b * (step_ * o_.ts_s - t0);
              us.push_back(u);
            }
            continue;
          }
          us.push_back(u);
        }
  }
  Eigen::MatrixXd r;
  Residuals(us, &r);
  Eigen::VectorXd yw(static_cast<Eigen::Index>(readings_.size()));
  for (size_t i = 0; i < readings_.size(); ++i)
    yw(static_cast<Eigen::Index>(i)) = (readings_[i].value - o_.ambient) * readings_[i].inv_sigma;
  std::vector<std::pair<double, int>> ranked;
  for (int s = 0; s < static_cast<int>(us.size()); ++s) {
    const Eigen::VectorXd gw = yw - r.col(s).head(yw.size());  // the model per unit amplitude, weighted
    const double gg = gw.squaredNorm();
    if (!(gg > 0) || !std::isfinite(gg)) continue;
    const double amp = std::min(std::max(gw.dot(yw) / gg, kMinAmplitude), kMaxAmplitude);
    us[static_cast<size_t>(s)](0) = std::log(amp);
    ranked.push_back({(yw - amp * gw).squaredNorm(), s});
  }
  std::sort(ranked.begin(), ranked.end());
  std::vector<Eigen::VectorXd> best;
  for (size_t k = 0; k < ranked.size() && static_cast<int>(k) < o_.starts_polished; ++k)
    best.push_back(us[static_cast<size_t>(ranked[k].second)]);
  return best;
}

double SourceEstimator::Restart(Eigen::MatrixXd* jtj) {
  ++status_.restarts;
  std::vector<Eigen::VectorXd> polish = RankedStarts();
  const bool warm = status_.fitted;
  if (warm) polish.push_back(u_);  // the warm fit competes on equal terms
  double best = std::numeric_limits<double>::infinity();
  size_t best_k = 0;
  Eigen::VectorXd best_u = u_;
  double best_lambda = lambda_;
  Eigen::MatrixXd best_h;
  for (size_t k = 0; k < polish.size(); ++k) {
    Eigen::VectorXd u = polish[k];
    double lambda = 1e-2, ssr = Ssr(u);
    Eigen::MatrixXd h;
    for (int it = 0; it < o_.iterations_restart; ++it) ssr = Iterate(&u, &lambda, &h);
    if (ssr < best) {
      best = ssr;
      best_k = k;
      best_u = u;
      best_lambda = lambda;
      best_h = h;
    }
  }
  if (!std::isfinite(best)) return Ssr(u_);
  if (warm && best_k + 1 != polish.size()) ++status_.restarts_kept;
  u_ = best_u;
  lambda_ = best_lambda;
  *jtj = best_h;
  return best;
}

bool SourceEstimator::PolishPending(double warm_ssr) {
  if (pending_.empty()) return false;
  Pending& c = pending_.front();
  double ssr = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd h;
  const int n = std::min(o_.polish_per_step, o_.iterations_restart - c.iterations);
  for (int it = 0; it < n; ++it) ssr = Iterate(&c.u, &c.lambda, &h);
  c.iterations += n;
  if (c.iterations < o_.iterations_restart) return false;
  const bool better = ssr < warm_ssr;  // both on this step's readings
  if (better) {
    u_ = c.u;
    lambda_ = c.lambda;
    ++status_.restarts_kept;
  }
  pending_.erase(pending_.begin());
  return better;
}

void SourceEstimator::Analyse(const std::vector<RawReading>& readings) {
  Store(readings);
  Fit(!readings.empty());
}

void SourceEstimator::Store(const std::vector<RawReading>& readings) {
  const GridGeometry& g = o_.domain;
  for (const auto& rd : readings) {
    if (!std::isfinite(rd.x) || !std::isfinite(rd.y) || !std::isfinite(rd.value) || !std::isfinite(rd.noise_std) ||
        !(rd.noise_std > 0)) {
      ++status_.rejected_nonfinite;
      continue;
    }
    if (rd.x < g.x0 || rd.x > g.x0 + lx_ || rd.y < g.y0 || rd.y > g.y0 + ly_) {
      ++status_.rejected_outside;
      continue;
    }
    if (status_.fitted) {  // the fit so far predicts this reading: the running out-of-sample chi^2
      const double e = (rd.value - o_.ambient - Value(shape_, rd.x, rd.y, step_ * o_.ts_s)) / rd.noise_std;
      predictive_.push_back(std::isfinite(e) ? e * e : kPredictiveCap);
      if (predictive_.size() > static_cast<size_t>(kPredictiveWindow)) predictive_.pop_front();
      double sum = 0;
      for (double v : predictive_) sum += std::min(v, kPredictiveCap);
      status_.predictive_chi2 = sum / static_cast<double>(predictive_.size());
      ++status_.predicted;
    }
    readings_.push_back({rd.x, rd.y, rd.value, 1.0 / rd.noise_std, step_});
    ++status_.assimilated;
    max_excess_ = std::max(max_excess_, rd.value - o_.ambient);
    if (first_seen_step_ < 0 && rd.value - o_.ambient > kSeenSigmas * rd.noise_std) first_seen_step_ = step_;
    if (cached_ + 1 == readings_.size() && cached_ < kMaxCachedReadings) {  // the sines are fixed by the position
      const size_t m = static_cast<size_t>(o_.modes);
      basis_.resize(basis_.size() + 2 * m);
      SineBasis(kPi / lx_, rd.x - g.x0, &basis_[basis_.size() - 2 * m]);
      SineBasis(kPi / ly_, rd.y - g.y0, &basis_[basis_.size() - m]);
      ++cached_;
    }
    if (readings_.size() > static_cast<size_t>(o_.max_readings)) Thin();
  }
}

void SourceEstimator::Thin() {
  // Every other reading of the older half goes (with its cached sines): a long mission keeps its
  // whole span at a coarser rate, and a fit's cost per step stays bounded.
  const size_t n = readings_.size(), half = n / 2, m2 = 2 * static_cast<size_t>(o_.modes);
  size_t w = 0, cached = 0;
  for (size_t i = 0; i < n; ++i) {
    if (i < half && i % 2 == 1) continue;
    readings_[w] = readings_[i];
    if (i < cached_) {  // the cache is contiguous from the first reading: kept ones stay so
      std::copy_n(&basis_[i * m2], m2, &basis_[w * m2]);
      ++cached;
    }
    ++w;
  }
  status_.thinned += static_cast<long long>(n - w);
  readings_.resize(w);
  cached_ = cached;
  basis_.resize(cached_ * m2);
}

void SourceEstimator::Fit(bool new_readings) {
  if (static_cast<int>(readings_.size()) < o_.min_readings || !new_readings) return;
  // The release's peak at t = 0 is at least the largest excess read since (a release only
  // spreads and decays): the amplitude's prior is centred a factor e above it.
  // A leak's rate: its peak grows as q sigma^2 / 2D ln(1 + 2 D t / sigma^2), of order q x 10 s at
  // the family's widths and D over a mission; the same factor e above.
  prior_mean_(0) = std::log(std::max(max_excess_ / (leaky() ? kLeakPeakPerRate : 1.0), kMinAmplitude)) + 1.0;
  double ssr;
  Eigen::MatrixXd jtj;  // J'J where the last Jacobian was taken (the fit before its last step)
  const bool due = static_cast<long long>(readings_.size()) >= next_restart_;
  if (due) next_restart_ = 2 * static_cast<long long>(readings_.size());
  if (due && static_cast<int>(readings_.size()) <= o_.restart_at_once_readings) {
    ssr = Restart(&jtj);  // a short record: the whole restart now
  } else {
    if (due) {  // a long record: rank the starts now, polish them a few iterations per step
      ++status_.restarts;
      pending_.clear();
      for (auto& u : RankedStarts()) pending_.push_back({u, 1e-2, 0});
    }
    ssr = Iterate(&u_, &lambda_, &jtj);
    for (int it = 1; it < o_.iterations_per_step; ++it) ssr = Iterate(&u_, &lambda_, &jtj);
    if (PolishPending(ssr)) ssr = Iterate(&u_, &lambda_, &jtj);  // a start won: its Jacobian for the covariance
  }
  const int p = parameters();
  const double nread = static_cast<double>(readings_.size());
  if (jtj.size() > 0 && jtj.allFinite() && std::isfinite(ssr)) {
    const double data = std::max(0.0, ssr - (u_ - prior_mean_).cwiseProduct(prior_inv_sd_).squaredNorm());
    const double s2 = std::max(1.0, data / std::max(1.0, nread - p));
    Eigen::MatrixXd ridge = jtj;
    ridge.diagonal().array() += 1e-12 * std::max(jtj.trace(), 1e-300);
    cov_u_ = s2 * ridge.ldlt().solve(Eigen::MatrixXd::Identity(p, p));
    status_.fitted = true;
    ++status_.fits;
    status_.chi2_per_reading = data / nread;
    if (status_.chi2_per_reading > o_.misfit_chi2) ++status_.misfit_steps;
  }
  shape_ = Prepare(u_);
}

void SourceEstimator::Forecast() { ++step_; }

void SourceEstimator::GridOf(const Shape& s, const GridGeometry& g, double t, std::vector<double>* out) const {
  out->assign(static_cast<size_t>(g.size()), 0.0);
  if (!s.ok) return;
  const int m = o_.modes;
  if (leaky()) {  // sines of the nodes x G x sines of the rows
    Eigen::MatrixXd gm, sx(g.nx, m), sy(m, g.ny);
    LeakModes(s, t, &gm);
    std::vector<double> b(static_cast<size_t>(m));
    for (int i = 0; i < g.nx; ++i) {
      SineBasis(kPi / lx_, g.x(i) - o_.domain.x0, b.data());
      sx.row(i) = Eigen::Map<const Eigen::RowVectorXd>(b.data(), m) * (s.amplitude * std::exp(s.ax * (g.x(i) - xc_)));
    }
    for (int j = 0; j < g.ny; ++j) {
      SineBasis(kPi / ly_, g.y(j) - o_.domain.y0, b.data());
      sy.col(j) = Eigen::Map<const Eigen::VectorXd>(b.data(), m) * std::exp(s.ay * (g.y(j) - yc_));
    }
    const Eigen::MatrixXd c = sx * gm * sy;  // nx x ny
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) (*out)[static_cast<size_t>(j * g.nx + i)] = c(i, j);
    return;
  }
  std::vector<double> cx(static_cast<size_t>(m)), cy(cx), basis(cx), wx(static_cast<size_t>(g.nx)),
      wy(static_cast<size_t>(g.ny));
  Decayed(s.bx, s.d, kPi / lx_, t, cx.data());
  Decayed(s.by, s.d, kPi / ly_, t, cy.data());
  for (int i = 0; i < g.nx; ++i) {
    SineBasis(kPi / lx_, g.x(i) - o_.domain.x0, basis.data());
    wx[static_cast<size_t>(i)] = std::exp(s.ax * (g.x(i) - xc_)) * Dot(cx.data(), basis.data(), m);
  }
  for (int j = 0; j < g.ny; ++j) {
    SineBasis(kPi / ly_, g.y(j) - o_.domain.y0, basis.data());
    wy[static_cast<size_t>(j)] = std::exp(s.ay * (g.y(j) - yc_)) * Dot(cy.data(), basis.data(), m);
  }
  const double a = s.amplitude * std::exp(s.rate * t);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      (*out)[static_cast<size_t>(j * g.nx + i)] = a * wx[static_cast<size_t>(i)] * wy[static_cast<size_t>(j)];
}

void SourceEstimator::MapOn(const GridGeometry& g, std::vector<double>* mean, std::vector<double>* stdev) const {
  const double t = step_ * o_.ts_s;
  std::vector<double> c;
  if (status_.fitted) GridOf(shape_, g, t, &c);
  else c.assign(static_cast<size_t>(g.size()), 0.0);
  mean->resize(c.size());
  for (size_t k = 0; k < c.size(); ++k) {
    const double e = std::isfinite(c[k]) ? c[k] : 0.0;
    (*mean)[k] = o_.ambient + (o_.nonnegative ? std::max(e, 0.0) : e);
  }
  if (!stdev) return;
  stdev->assign(c.size(), 0.0);
  if (!status_.fitted) return;
  // Delta method: var c = g' C g with g = dc/du by forward differences.
  const int p = parameters();
  Eigen::MatrixXd G(static_cast<Eigen::Index>(c.size()), p);
  std::vector<double> cj;
  for (int j = 0; j < p; ++j) {
    Eigen::VectorXd u = u_;
    u(j) += DiffStep(j);
    GridOf(Prepare(u), g, t, &cj);
    for (size_t k = 0; k < c.size(); ++k) G(static_cast<Eigen::Index>(k), j) = (cj[k] - c[k]) / DiffStep(j);
  }
  const Eigen::VectorXd var = ((G * cov_u_).array() * G.array()).rowwise().sum();
  for (size_t k = 0; k < c.size(); ++k) {
    const double v = var(static_cast<Eigen::Index>(k));
    (*stdev)[k] = std::isfinite(v) && v > 0 ? std::sqrt(v) : 0.0;
  }
}

FieldSample SourceEstimator::Probe(double x, double y) const {
  FieldSample f;
  f.z = o_.ambient;
  if (!status_.fitted) return f;
  const double t = step_ * o_.ts_s, h = 1e-4;  // m: central differences for the gradient
  const double c = Value(shape_, x, y, t);
  if (!std::isfinite(c)) return f;
  f.z = o_.ambient + (o_.nonnegative ? std::max(c, 0.0) : c);
  f.zx = (Value(shape_, x + h, y, t) - Value(shape_, x - h, y, t)) / (2 * h);
  f.zy = (Value(shape_, x, y + h, t) - Value(shape_, x, y - h, t)) / (2 * h);
  return f;
}

ThetaVec SourceEstimator::theta() const {
  ThetaVec th(static_cast<Eigen::Index>(o_.terms.size()));
  for (size_t i = 0; i < o_.terms.size(); ++i) {
    const double v = u_(lead() + static_cast<Eigen::Index>(i));
    th(static_cast<Eigen::Index>(i)) = o_.terms[i] == Term::kLap ? std::exp(v) : v;
  }
  return th;
}

ThetaMat SourceEstimator::theta_covariance() const {
  const Eigen::Index nt = static_cast<Eigen::Index>(o_.terms.size());
  ThetaMat c = ThetaMat::Zero(nt, nt);
  const ThetaVec th = theta();
  if (!status_.fitted) {  // the first guess's spread: D within a factor e, v and k of order 5e-3
    for (Eigen::Index i = 0; i < nt; ++i)
      c(i, i) = o_.terms[static_cast<size_t>(i)] == Term::kLap ? th(i) * th(i) : 2.5e-5;
    return c;
  }
  for (Eigen::Index i = 0; i < nt; ++i)
    for (Eigen::Index j = 0; j < nt; ++j) {
      const double si = o_.terms[static_cast<size_t>(i)] == Term::kLap ? th(i) : 1.0;  // dD/du = D
      const double sj = o_.terms[static_cast<size_t>(j)] == Term::kLap ? th(j) : 1.0;
      c(i, j) = si * sj * cov_u_(lead() + i, lead() + j);
    }
  return c;
}

std::string SourceEstimator::FitWarning() const {
  if (status_.misfit_steps == 0) return "";
  const char* shape = o_.shape == SourceShape::kPuff   ? "one Gaussian release"
                      : o_.shape == SourceShape::kLeak ? "one Gaussian leak"
                                                       : "one Gaussian leak that stops and starts again";
  return std::string("estimator.kind = source: the readings do not fit ") + shape + " on " +
         std::to_string(status_.misfit_steps) + " of " + std::to_string(status_.fits) +
         " fitted steps (chi^2 per reading " + std::to_string(status_.chi2_per_reading) + " at the end, threshold " +
         std::to_string(o_.misfit_chi2) + "): theta and the map assume a shape the field does not have";
}

Eigen::Vector4d SourceEstimator::release() const {
  return Eigen::Vector4d(std::exp(u_(0)), u_(1), u_(2), std::exp(u_(3)));
}

Eigen::VectorXd SourceEstimator::release_std() const {
  Eigen::VectorXd sd = Eigen::VectorXd::Zero(7);
  if (!status_.fitted) return sd;
  for (int j = 0; j < lead(); ++j) sd(j) = std::sqrt(std::max(cov_u_(j, j), 0.0));
  sd(0) *= std::exp(u_(0));  // d A = A d log A
  sd(3) *= std::exp(u_(3));
  return sd;
}

}  // namespace coplan
