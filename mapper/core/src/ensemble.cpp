#include "coplan/ensemble.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "coplan/invalid.hpp"

namespace coplan {

namespace {
// Sample standard deviation of one state row over the members.
template <class Row>
double SampleSd(const Row& xr, int n) {
  return std::sqrt((xr.array() - xr.mean()).square().sum() / (n - 1));
}
}  // namespace

double GaspariCohn(double r, double support) {
  const double c = 0.5 * support;
  const double z = std::abs(r) / c;
  if (z >= 2.0) return 0.0;
  const double z2 = z * z, z3 = z2 * z, z4 = z3 * z, z5 = z4 * z;
  if (z <= 1.0) return -0.25 * z5 + 0.5 * z4 + 0.625 * z3 - 5.0 / 3.0 * z2 + 1.0;
  return z5 / 12.0 - 0.5 * z4 + 0.625 * z3 + 5.0 / 3.0 * z2 - 5.0 * z + 4.0 - 2.0 / (3.0 * z);
}

bool EnsembleOptions::IsValid(std::string* error) const {
  std::string e;
  if (!grid.IsValid(&e)) return Invalid(error, e);
  if (!(ts_s > 0) || !std::isfinite(ts_s)) return Invalid(error, "ts must be > 0");
  if (!std::isfinite(ambient)) return Invalid(error, "ambient must be finite");
  if (members < 4) return Invalid(error, "members must be >= 4");
  // Memory: the members x nodes state (the scenario caps members at 10000 and nodes at 512^2).
  if (static_cast<double>(members) * grid.size() > kMaxEnsembleValues)
    return Invalid(error, "members x grid nodes must be <= 1e8");
  if (terms.empty()) return Invalid(error, "at least one term is needed");
  for (Term t : terms)
    if (t != Term::kLap && t != Term::kZx && t != Term::kZy && t != Term::kZ)
      return Invalid(
          error, "term '" + TermName(t) + "' is not supported by the ensemble estimator (supported: lap, z_x, z_y, z)");
  for (size_t i = 0; i < terms.size(); ++i)
    for (size_t j = i + 1; j < terms.size(); ++j)
      if (terms[i] == terms[j]) return Invalid(error, "term '" + TermName(terms[i]) + "' is listed twice");
  auto posf = [](double v) { return v > 0 && std::isfinite(v); };
  if (!posf(d_median_m2_s) || !posf(d_log_std) || !posf(v_std_m_s) || !posf(decay_std_1_s))
    return Invalid(error, "prior spreads and the prior median of D must be finite and > 0");
  if (!posf(d_log_floor) || !posf(v_floor_m_s) || !posf(decay_floor_1_s))
    return Invalid(error, "spread floors must be finite and > 0");
  if (!posf(min_diffusivity) || !(max_diffusivity > min_diffusivity) || !std::isfinite(max_diffusivity))
    return Invalid(error, "need 0 < min_diffusivity < max_diffusivity");
  if (!posf(max_speed)) return Invalid(error, "max_speed must be finite and > 0");
  if (!(safety > 0 && safety <= 1)) return Invalid(error, "safety must be in (0, 1]");
  if (max_substeps < 1 || max_substeps > 100000) return Invalid(error, "max_substeps must be in [1, 100000]");
  if (blobs_max < 0 || blobs_max > 100) return Invalid(error, "blobs_max must be in [0, 100]");
  if (!posf(blob_amplitude_min) || !(blob_amplitude_max >= blob_amplitude_min) || !std::isfinite(blob_amplitude_max))
    return Invalid(error, "need 0 < blob_amplitude_min <= blob_amplitude_max");
  if (!posf(blob_sigma_min_m) || !(blob_sigma_max_m >= blob_sigma_min_m) || !std::isfinite(blob_sigma_max_m))
    return Invalid(error, "need 0 < blob_sigma_min_m <= blob_sigma_max_m");
  if (!posf(localisation_m)) return Invalid(error, "localisation_m must be finite and > 0");
  if (!(rtps_field >= 0 && rtps_field <= 1) || !(rtps_theta >= 0 && rtps_theta <= 1))
    return Invalid(error, "rtps factors must be in [0, 1]");
  if (!(gate_sigma >= 0) || !std::isfinite(gate_sigma)) return Invalid(error, "gate_sigma must be >= 0");
  if (!(huber_sigma >= 0) || !std::isfinite(huber_sigma)) return Invalid(error, "huber_sigma must be >= 0");
  if (huber_sigma > 0 && gate_sigma > 0 && !(huber_sigma < gate_sigma))
    return Invalid(error,
                   "huber_sigma must be below gate_sigma (or the gate off, 0): beyond the gate a reading is refused");
  if (!(divergence_nis > 1) || !std::isfinite(divergence_nis)) return Invalid(error, "divergence_nis must be > 1");
  if (nis_window < 1 || nis_window > 1000000) return Invalid(error, "nis_window must be in [1, 1e6]");
  if (!(gate_distrust_share >= 0 && gate_distrust_share < 1))
    return Invalid(error, "gate_distrust_share must be in [0, 1)");
  if (!(gate_distrust_inflation >= 1 && gate_distrust_inflation <= 10))
    return Invalid(error, "gate_distrust_inflation must be in [1, 10]");
  if (!(collapse_ratio >= 0 && collapse_ratio < 1)) return Invalid(error, "collapse_ratio must be in [0, 1)");
  const std::pair<const char*, double> nonnegative_finite[] = {{"release_rate_std", release_rate_std},
                                                               {"release_rate_walk", release_rate_walk},
                                                               {"release_position_walk_m", release_position_walk_m},
                                                               {"v_walk_m_s", v_walk_m_s}};
  for (const auto& [name, v] : nonnegative_finite)
    if (!(v >= 0) || !std::isfinite(v)) return Invalid(error, std::string(name) + " must be finite and >= 0");
  if (!posf(release_sigma_m)) return Invalid(error, "release_sigma_m must be finite and > 0");
  if (!(field_error_rel >= 0) || !(field_error_rel <= 1)) return Invalid(error, "field_error_rel must be in [0, 1]");
  if (!posf(field_error_length_m)) return Invalid(error, "field_error_length_m must be finite and > 0");
  if (field_error_modes < 1 || field_error_modes > 1024)
    return Invalid(error, "field_error_modes must be in [1, 1024]");
  return Identifier().IsValid(error);
}

IdentifierOptions EnsembleOptions::Identifier() const {
  IdentifierOptions id = identifier;
  id.source.domain = grid;
  id.source.ts_s = ts_s;
  id.source.ambient = ambient;
  id.source.terms = terms;
  id.source.nonnegative = nonnegative;
  return id;
}

double EnsembleEstimator::ToTheta(int i, double u) const {
  switch (o_.terms[static_cast<size_t>(i)]) {
    case Term::kLap:
      return std::exp(u);
    default:
      return u;
  }
}

EnsembleEstimator::EnsembleEstimator(const EnsembleOptions& o) : o_(o), rng_(o.seed) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("ensemble: " + why);
  if (o.identifier.enabled) id_.emplace_back(o.Identifier());
  p_ = static_cast<int>(o_.terms.size());
  r_ = o_.release_rate_std > 0 ? 3 : 0;
  const GridGeometry& g = o_.grid;
  const int nc = g.size(), n = o_.members;
  x_.resize(nc + p_ + r_, n);
  // Initial members: ambient + 1..blobs_max blobs; theta from the prior. Draw order fixed
  // (member by member) so a seed fixes every bit.
  const double lx = g.x(g.nx - 1), ly = g.y(g.ny - 1);
  for (int m = 0; m < n; ++m) {
    for (int c = 0; c < nc; ++c) x_(c, m) = o_.ambient;
    const int blobs =
        o_.blobs_max > 0 ? 1 + std::min(o_.blobs_max - 1, static_cast<int>(rng_.Uniform() * o_.blobs_max)) : 0;
    for (int b = 0; b < blobs; ++b) {
      const double amp =
          o_.blob_amplitude_min * std::pow(o_.blob_amplitude_max / o_.blob_amplitude_min, rng_.Uniform());
      const double sig = o_.blob_sigma_min_m + (o_.blob_sigma_max_m - o_.blob_sigma_min_m) * rng_.Uniform();
      const double cx = g.x0 + lx * rng_.Uniform(), cy = g.y0 + ly * rng_.Uniform();
      for (int j = 1; j < g.ny - 1; ++j)
        for (int i = 1; i < g.nx - 1; ++i) {
          const double dx = g.x(i) - cx, dy = g.y(j) - cy;
          x_(j * g.nx + i, m) += amp * std::exp(-(dx * dx + dy * dy) / (2 * sig * sig));
        }
    }
    for (int t = 0; t < p_; ++t) {
      const double z = rng_.Next();
      switch (o_.terms[static_cast<size_t>(t)]) {
        case Term::kLap:
          x_(nc + t, m) = std::log(o_.d_median_m2_s) + o_.d_log_std * z;
          break;
        case Term::kZ:
          x_(nc + t, m) = o_.decay_std_1_s * z;
          break;
        default:
          x_(nc + t, m) = o_.v_std_m_s * z;
          break;
      }
    }
    if (r_ > 0) {  // drawn after theta: without a release every draw is as before
      x_(nc + p_, m) = o_.release_rate_std * std::abs(rng_.Next());
      x_(nc + p_ + 1, m) = g.x(1) + (g.x(g.nx - 2) - g.x(1)) * rng_.Uniform();
      x_(nc + p_ + 2, m) = g.y(1) + (g.y(g.ny - 2) - g.y(1)) * rng_.Uniform();
    }
  }
  member_.resize(static_cast<size_t>(nc));
  scratch_.resize(static_cast<size_t>(nc));
  h_.resize(n);
  a_.resize(n);
}

bool EnsembleEstimator::SetState(const StateMatrix& x) {
  if (x.rows() != x_.rows() || x.cols() != x_.cols()) return false;
  x_ = x;
  mean_ok_ = false;
  return true;
}

void EnsembleEstimator::Forecast() {
  mean_ok_ = false;
  if (!id_.empty()) id_.front().Forecast();
  const GridGeometry& g = o_.grid;
  const int nc = g.size();
  ModelOperator op;
  op.terms = o_.terms;
  op.theta.assign(static_cast<size_t>(p_), 0.0);
  status_.last_substeps_max = 0;
  for (int m = 0; m < o_.members; ++m) {
    for (int t = 0; t < p_; ++t) {
      double th = ToTheta(t, x_(nc + t, m));
      switch (o_.terms[static_cast<size_t>(t)]) {
        case Term::kLap:
          th = std::min(std::max(th, o_.min_diffusivity), o_.max_diffusivity);
          break;
        case Term::kZ:
          th = std::min(th, 0.0);
          break;  // decay only: growth is unbounded
        default:
          th = std::min(std::max(th, -o_.max_speed), o_.max_speed);
          break;
      }
      op.theta[static_cast<size_t>(t)] = std::isfinite(th) ? th : 0.0;
    }
    // Central advection needs D >= |v| h / 2 (cell Peclet <= 1): raise D (or add the term).
    const double dmin = MinStableDiffusivity(g, op);
    ModelOperator run = op;
    bool has_lap = false;
    for (size_t t = 0; t < run.terms.size(); ++t)
      if (run.terms[t] == Term::kLap) {
        run.theta[t] = std::max(run.theta[t], dmin);
        has_lap = true;
      }
    if (!has_lap && dmin > 0) {
      run.terms.push_back(Term::kLap);
      run.theta.push_back(dmin);
    }
    const double dt = StableExplicitStep(g, run, 0.0, 0.0, o_.safety);
    const int n = std::min(o_.max_substeps, std::max(1, static_cast<int>(std::ceil(o_.ts_s / dt - 1e-12))));
    status_.last_substeps_max = std::max(status_.last_substeps_max, n);
    for (int c = 0; c < nc; ++c) member_[static_cast<size_t>(c)] = x_(c, m);
    ExplicitSteps(g, run, o_.ts_s / n, n, nullptr, &member_, &scratch_);
    for (int c = 0; c < nc; ++c) x_(c, m) = member_[static_cast<size_t>(c)];
  }
  if (o_.field_error_rel > 0) AddFieldError();
  if (r_ > 0) AddRelease();
  if (leak_identified()) AddIdentifiedLeak();
  if (o_.v_walk_m_s > 0) {  // a flow that changes over the mission (a room's air): v drifts
    const double w = o_.v_walk_m_s * std::sqrt(o_.ts_s);
    for (int t = 0; t < p_; ++t)
      if (o_.terms[static_cast<size_t>(t)] == Term::kZx || o_.terms[static_cast<size_t>(t)] == Term::kZy)
        for (int m = 0; m < o_.members; ++m) x_(nc + t, m) += w * rng_.Next();
  }
  RepairNonFinite();
}

void EnsembleEstimator::AddIdentifiedLeak() {
  const SourceEstimator& f = *id_.front().leaky();
  const Eigen::Vector4d r = f.release();  // rate, x, y, sigma
  const double t1 = f.time_s(), on = f.OnTime(t1 - o_.ts_s, t1);
  if (!(on > 0) || !(r(0) > 0) || !r.allFinite()) return;
  const GridGeometry& g = o_.grid;
  const double inv2s2 = 1.0 / (2 * r(3) * r(3));
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double dx = g.x(i) - r(1), dy = g.y(j) - r(2);
      const double w = on * r(0) * std::exp(-(dx * dx + dy * dy) * inv2s2);
      if (w > 0) x_.row(j * g.nx + i).array() += w;
    }
}

double ReflectInto(double v, double lo, double hi) {
  if (!std::isfinite(v)) return v;
  if (!(hi > lo)) return lo;  // a grid of one interior node: the centre is that node
  const double w = hi - lo, u = std::fmod(v - lo, 2 * w);
  const double f = u < 0 ? u + 2 * w : u;  // in [0, 2w)
  return lo + (f <= w ? f : 2 * w - f);
}

void EnsembleEstimator::AddRelease() {
  const GridGeometry& g = o_.grid;
  const int nc = g.size(), rq = nc + p_;
  const double sig = o_.release_sigma_m, reach = 4 * sig, inv2s2 = 1.0 / (2 * sig * sig);
  for (int m = 0; m < o_.members; ++m) {
    // The centre is in the room's interior (FoldReleaseIntoRoom after every change of it).
    const double q = x_(rq, m), cx = x_(rq + 1, m), cy = x_(rq + 2, m);
    if (!(q > 0) || !std::isfinite(cx) || !std::isfinite(cy)) continue;
    // Interior nodes within 4 sigma of the centre (beyond, the Gaussian is below 3.4e-4 of q).
    const int i0 = std::max(1, static_cast<int>(std::floor((cx - reach - g.x0) / g.dx)));
    const int i1 = std::min(g.nx - 2, static_cast<int>(std::ceil((cx + reach - g.x0) / g.dx)));
    const int j0 = std::max(1, static_cast<int>(std::floor((cy - reach - g.y0) / g.dy)));
    const int j1 = std::min(g.ny - 2, static_cast<int>(std::ceil((cy + reach - g.y0) / g.dy)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double dx = g.x(i) - cx, dy = g.y(j) - cy;
        x_(j * g.nx + i, m) += o_.ts_s * q * std::exp(-(dx * dx + dy * dy) * inv2s2);
      }
  }
  const double walk = o_.release_rate_walk * std::sqrt(o_.ts_s),
               pwalk = o_.release_position_walk_m * std::sqrt(o_.ts_s);
  if (walk > 0)
    for (int m = 0; m < o_.members; ++m) x_(rq, m) += walk * rng_.Next();
  if (pwalk > 0) {
    for (int m = 0; m < o_.members; ++m) {
      x_(rq + 1, m) += pwalk * rng_.Next();
      x_(rq + 2, m) += pwalk * rng_.Next();
    }
    FoldReleaseIntoRoom();
  }
}

void EnsembleEstimator::AddFieldError() {
  // xi(x, y) = sqrt(2 / K) sum_k cos(kx_k x + ky_k y + phi_k), k ~ N(0, I / l^2), phi ~ U(0, 2 pi):
  // unit variance, correlation exp(-r^2 / (2 l^2)) as K grows. Each cosine is separable,
  // cos(a + b) = cos a cos b - sin a sin b with a = kx x + phi, b = ky y, so a member costs
  // K (nx + ny) trigonometric calls and 2 K nx ny products.
  const GridGeometry& g = o_.grid;
  const int nx = g.nx, ny = g.ny, modes = o_.field_error_modes;
  const double s = o_.field_error_rel * std::sqrt(o_.ts_s), amp = std::sqrt(2.0 / modes);
  const double inv_l = 1.0 / o_.field_error_length_m, two_pi = 6.283185307179586;
  xi_.resize(static_cast<size_t>(nx) * ny);
  ca_.resize(static_cast<size_t>(nx));
  sa_.resize(static_cast<size_t>(nx));
  cb_.resize(static_cast<size_t>(ny));
  sb_.resize(static_cast<size_t>(ny));
  for (int m = 0; m < o_.members; ++m) {
    std::fill(xi_.begin(), xi_.end(), 0.0);
    for (int k = 0; k < modes; ++k) {
      const double kx = rng_.Next() * inv_l, ky = rng_.Next() * inv_l, phi = two_pi * rng_.Uniform();
      // sincos: one argument reduction for both (glibc's gives the bits of sin and cos).
      for (int i = 0; i < nx; ++i)
        ::sincos(kx * g.x(i) + phi, &sa_[static_cast<size_t>(i)], &ca_[static_cast<size_t>(i)]);
      for (int j = 0; j < ny; ++j) ::sincos(ky * g.y(j), &sb_[static_cast<size_t>(j)], &cb_[static_cast<size_t>(j)]);
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          xi_[static_cast<size_t>(j * nx + i)] += ca_[static_cast<size_t>(i)] * cb_[static_cast<size_t>(j)] -
                                                  sa_[static_cast<size_t>(i)] * sb_[static_cast<size_t>(j)];
    }
    // Log-normal: the excess keeps its sign and, in expectation, its value.
    for (int c = 0; c < nx * ny; ++c)
      x_(c, m) = o_.ambient + (x_(c, m) - o_.ambient) * std::exp(s * amp * xi_[static_cast<size_t>(c)] - 0.5 * s * s);
  }
}

void EnsembleEstimator::FoldReleaseIntoRoom() {
  // The release is in the room: a centre moved beyond the interior (by the analysis, whose
  // release rows are not localised, or the walk) is reflected back into it. Clamped where it was
  // used instead, every such member emitted at the wall, and the info law kept looking there (on
  // the lab recording the formation sat in a corner for 90 steps).
  const GridGeometry& g = o_.grid;
  const int rq = g.size() + p_;
  for (int m = 0; m < o_.members; ++m) {
    x_(rq + 1, m) = ReflectInto(x_(rq + 1, m), g.x(1), g.x(g.nx - 2));
    x_(rq + 2, m) = ReflectInto(x_(rq + 2, m), g.y(1), g.y(g.ny - 2));
  }
}

EnsembleEstimator::Peak EnsembleEstimator::MembersPeak() const {
  const GridGeometry& g = o_.grid;
  const int n = o_.members;
  Eigen::ArrayXd xs(n), ys(n);
  for (int m = 0; m < n; ++m) {
    int best = g.nx + 1;  // node (1, 1): interior
    for (int j = 1; j < g.ny - 1; ++j)
      for (int i = 1; i < g.nx - 1; ++i)
        if (x_(j * g.nx + i, m) > x_(best, m)) best = j * g.nx + i;
    xs(m) = g.x(best % g.nx);
    ys(m) = g.y(best / g.nx);
  }
  Peak p;
  p.x_m = xs.mean();
  p.y_m = ys.mean();
  p.x_std = n > 1 ? std::sqrt((xs - p.x_m).square().sum() / (n - 1)) : 0.0;
  p.y_std = n > 1 ? std::sqrt((ys - p.y_m).square().sum() / (n - 1)) : 0.0;
  return p;
}

EnsembleEstimator::Release EnsembleEstimator::release() const {
  Release r;
  if (r_ == 0) return r;
  const int rq = o_.grid.size() + p_, n = o_.members;
  const Eigen::ArrayXd q = x_.row(rq).transpose().array().max(0.0);
  r.rate = q.mean();
  r.rate_std = SampleSd(q, n);
  r.x_m = x_.row(rq + 1).mean();
  r.x_std = SampleSd(x_.row(rq + 1), n);
  r.y_m = x_.row(rq + 2).mean();
  r.y_std = SampleSd(x_.row(rq + 2), n);
  return r;
}

void EnsembleEstimator::RepairNonFinite() {
  // The usual case in one vectorised pass: a NaN or inf anywhere makes the sum non-finite (an
  // overflowing sum of finite values only sends us to the exact check below).
  if (std::isfinite(x_.sum())) return;
  const int n = o_.members;
  std::vector<int> bad, good;
  for (int m = 0; m < n; ++m) (x_.col(m).allFinite() ? good : bad).push_back(m);
  if (bad.empty() || good.size() < 2) return;
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(x_.rows());
  for (int m : good) mean += x_.col(m);
  mean /= static_cast<double>(good.size());
  for (int m : bad) {
    const int donor = good[std::min(good.size() - 1, static_cast<size_t>(rng_.Uniform() * good.size()))];
    x_.col(m) = mean + (x_.col(donor) - mean);
    ++status_.reset_members;
  }
}

double EnsembleEstimator::Localisation(int cell, double x, double y) const {
  const GridGeometry& g = o_.grid;
  const int i = cell % g.nx, j = cell / g.nx;
  const double dx = g.x(i) - x, dy = g.y(j) - y, d2 = dx * dx + dy * dy;  // metres: no overflow to guard
  if (d2 >= o_.localisation_m * o_.localisation_m) return 0.0;            // beyond the support (2 c)
  return GaspariCohn(std::sqrt(d2), o_.localisation_m);
}

void EnsembleEstimator::Assimilate(const Reading& r, double* predicted_sd) {
  *predicted_sd = -1;
  if (!std::isfinite(r.x) || !std::isfinite(r.y) || !std::isfinite(r.value) || !(r.noise_std > 0) ||
      !std::isfinite(r.noise_std)) {
    ++status_.rejected_nonfinite;
    return;
  }
  last_noise_std_ = r.noise_std;
  const GridGeometry& g = o_.grid;
  const double fx = (r.x - g.x0) / g.dx, fy = (r.y - g.y0) / g.dy;
  if (!(fx >= 0 && fy >= 0 && fx <= g.nx - 1 && fy <= g.ny - 1)) {
    ++status_.rejected_outside;
    return;
  }
  const int i = std::min(static_cast<int>(fx), g.nx - 2), j = std::min(static_cast<int>(fy), g.ny - 2);
  const int n = o_.members;
  // h_n = H x_n: Catmull-Rom bicubic weights over the 4 x 4 nodes about r (indices clamped at
  // the walls). A bilinear H would have no curvature inside a cell: it flattens a peak between
  // nodes, and the filter then answers with a too-small D (measured: -10 % on advection.json).
  double wx[4], wy[4];
  CatmullRomWeights(fx - i, wx);
  CatmullRomWeights(fy - j, wy);
  h_.setZero();
  for (int b = 0; b < 4; ++b) {
    const int jj = std::min(std::max(j - 1 + b, 0), g.ny - 1);
    for (int a = 0; a < 4; ++a) {
      const int ii = std::min(std::max(i - 1 + a, 0), g.nx - 1);
      const double w = wx[a] * wy[b];
      if (w != 0.0) h_ += w * x_.row(jj * g.nx + ii).transpose();
    }
  }
  const double hbar = h_.mean();
  a_ = h_.array() - hbar;
  const double s2 = a_.squaredNorm() / (n - 1);
  double R = r.noise_std * r.noise_std;
  const double d = r.value - hbar;
  *predicted_sd = std::sqrt(s2);
  const double nis = d * d / (s2 + R);
  if (!Weigh(d, s2, nis, &R)) return;
  const double alpha = 1.0 / (1.0 + std::sqrt(R / (s2 + R)));
  const double inv = 1.0 / ((s2 + R) * (n - 1));
  // Rows within the localisation support: a box of cells about r (walls are never updated).
  const int rad_i = static_cast<int>(std::min<double>(g.nx, std::ceil(o_.localisation_m / g.dx) + 1));
  const int rad_j = static_cast<int>(std::min<double>(g.ny, std::ceil(o_.localisation_m / g.dy) + 1));
  auto update_row = [&](int row, double rho) {
    auto xr = x_.row(row);
    // K_j = rho cov(x_j, h) / (s2 + R); a_ sums to zero, so x_j's own mean drops out of the dot.
    const double k = rho * xr.dot(a_) * inv;
    if (k == 0.0) return;
    xr += (k * (d - alpha * a_.array())).matrix().transpose();
  };
  for (int jj = std::max(1, j - rad_j); jj <= std::min(g.ny - 2, j + 1 + rad_j); ++jj)
    for (int ii = std::max(1, i - rad_i); ii <= std::min(g.nx - 2, i + 1 + rad_i); ++ii) {
      const int c = jj * g.nx + ii;
      const double rho = Localisation(c, r.x, r.y);
      if (rho > 0) update_row(c, rho);
    }
  for (int t = 0; t < p_ + r_; ++t) update_row(g.size() + t, 1.0);  // theta and the release: not localised
  ++status_.assimilated;
  const double w = 1.0 / std::min<long long>(status_.assimilated, o_.nis_window);
  status_.nis_mean += w * (nis - status_.nis_mean);
}

bool EnsembleEstimator::Weigh(double d, double s2, double nis, double* R) {
  ++status_.judged;
  const double w = 1.0 / std::min<long long>(status_.judged, o_.nis_window);
  status_.nis_all_mean += w * (nis - status_.nis_all_mean);
  const bool refuse = o_.gate_sigma > 0 && nis > o_.gate_sigma * o_.gate_sigma;
  status_.gated_share += w * ((refuse ? 1.0 : 0.0) - status_.gated_share);
  if (refuse && distrust_gate_) {
    ++status_.readmitted;
  } else if (refuse) {
    ++status_.rejected_gate;
    return false;
  }
  // Bounded influence: beyond huber_sigma the reading's noise is inflated until its normalised
  // innovation is huber_sigma. It still pulls (a misfit that persists is the model's, and is
  // corrected), an isolated spike moves the ensemble by at most huber_sigma predicted sigmas.
  if (o_.huber_sigma > 0 && nis > o_.huber_sigma * o_.huber_sigma) {
    ++status_.downweighted;
    *R = d * d / (o_.huber_sigma * o_.huber_sigma) - s2;
  }
  return true;
}

void EnsembleEstimator::ApplySpreadRules(const Eigen::VectorXd& prior_sd) {
  const int nc = o_.grid.size(), n = o_.members;
  for (Eigen::Index row = 0; row < x_.rows(); ++row) {
    auto xr = x_.row(row);
    const double mean = xr.mean();
    const double sa = SampleSd(xr, n);
    const bool is_theta = row >= nc && row < nc + p_;
    const double rtps = row >= nc ? o_.rtps_theta : o_.rtps_field;  // the release's rows as theta's
    double scale = 1.0;
    if (sa > 0 && rtps > 0) scale = 1.0 + rtps * (prior_sd(row) - sa) / sa;
    if (is_theta) {
      const int t = static_cast<int>(row - nc);
      const Term term = o_.terms[static_cast<size_t>(t)];
      const double floor = term == Term::kLap ? o_.d_log_floor : term == Term::kZ ? o_.decay_floor_1_s : o_.v_floor_m_s;
      if (sa * scale < floor && sa > 0) scale = floor / sa;
    }
    if (scale != 1.0) xr = ((xr.array() - mean) * scale + mean).matrix();
  }
}

void EnsembleEstimator::Analyse(const std::vector<Reading>& readings) {
  mean_ok_ = false;
  const int n = o_.members;
  Eigen::VectorXd prior_sd(x_.rows());
  for (Eigen::Index row = 0; row < x_.rows(); ++row) prior_sd(row) = SampleSd(x_.row(row), n);
  double spread_sum = 0, noise_sum = 0;
  int used = 0;
  for (const Reading& r : readings) {
    double sd = -1;
    Assimilate(r, &sd);
    if (sd >= 0) {
      spread_sum += sd;
      noise_sum += r.noise_std;
      ++used;
    }
  }
  if (used > 0 && spread_sum < o_.collapse_ratio * noise_sum) ++status_.collapsed_steps;
  ApplySpreadRules(prior_sd);
  if (r_ > 0) FoldReleaseIntoRoom();
  // The gate's refusals as evidence against the state (options: gate_distrust_share).
  if (o_.gate_distrust_share > 0 && status_.judged >= o_.nis_window) {
    if (!distrust_gate_ && status_.gated_share > o_.gate_distrust_share) {
      distrust_gate_ = true;
      ++status_.distrust_events;
      Inflate(o_.gate_distrust_inflation, true);
      AddPriorSpread();
    } else if (distrust_gate_ && status_.gated_share < 0.5 * o_.gate_distrust_share &&
               status_.nis_all_mean < 0.5 * (1 + o_.divergence_nis)) {
      distrust_gate_ = false;
    }
  }
  // Divergence: innovations persistently larger than the ensemble predicts.
  if (status_.assimilated >= o_.nis_window && status_.nis_mean > o_.divergence_nis) {
    if (!diverged_) {
      ++status_.divergence_events;
      Inflate(std::min(3.0, std::sqrt(status_.nis_mean)), false);
    }
    diverged_ = true;
  } else if (status_.nis_mean < 0.5 * (1 + o_.divergence_nis)) {
    diverged_ = false;
  }
  RepairNonFinite();
  if (!id_.empty()) {
    const SourceEstimator* was = id_.front().leaky();
    id_.front().Analyse(readings);
    if (leak_identified()) AdoptLeakTheta();
    // theta is another estimator's from here: whether it settles is judged from here on.
    if (id_.front().leaky() != was) trail_.clear();
  }
  const ThetaVec th = theta();
  trail_.emplace_back(th.data(), th.data() + th.size());
  if (trail_.size() > static_cast<size_t>(kSettleSteps) + 1) trail_.pop_front();
}

void EnsembleEstimator::AddPriorSpread() {
  const GridGeometry& g = o_.grid;
  const int nc = g.size(), n = o_.members;
  const double lx = g.x(g.nx - 1), ly = g.y(g.ny - 1);
  Eigen::MatrixXd add = Eigen::MatrixXd::Zero(nc, n);
  for (int m = 0; m < n; ++m) {
    const double amp = o_.blob_amplitude_min * std::pow(o_.blob_amplitude_max / o_.blob_amplitude_min, rng_.Uniform());
    const double sig = o_.blob_sigma_min_m + (o_.blob_sigma_max_m - o_.blob_sigma_min_m) * rng_.Uniform();
    const double cx = g.x0 + lx * rng_.Uniform(), cy = g.y0 + ly * rng_.Uniform();
    for (int j = 1; j < g.ny - 1; ++j)
      for (int i = 1; i < g.nx - 1; ++i) {
        const double dx = g.x(i) - cx, dy = g.y(j) - cy;
        add(j * g.nx + i, m) = amp * std::exp(-(dx * dx + dy * dy) / (2 * sig * sig));
      }
  }
  const Eigen::VectorXd mean = add.rowwise().mean();
  x_.topRows(nc) += add.colwise() - mean;
}

void EnsembleEstimator::Inflate(double f, bool theta) {
  const int rows = o_.grid.size() + (theta ? p_ : 0);
  for (int c = 0; c < rows; ++c) {
    auto xr = x_.row(c);
    const double mean = xr.mean();
    xr = ((xr.array() - mean) * f + mean).matrix();
  }
}

const std::vector<double>& EnsembleEstimator::FieldMean() const {
  if (!mean_ok_) {
    const int nc = o_.grid.size();
    mean_.resize(static_cast<size_t>(nc));
    for (int c = 0; c < nc; ++c) mean_[static_cast<size_t>(c)] = x_.row(c).mean();
    mean_ok_ = true;
  }
  return mean_;
}

FieldSample EnsembleEstimator::Probe(double x, double y) const {
  if (leak_identified()) return id_.front().leaky()->Probe(x, y);
  return CatmullRomProbe(o_.grid, FieldMean(), x, y);
}

void EnsembleEstimator::MapOn(const GridGeometry& g, std::vector<double>* mean, std::vector<double>* stdev) const {
  if (leak_identified()) {
    id_.front().leaky()->MapOn(g, mean, stdev);
    return;
  }
  const int nc = o_.grid.size(), n = o_.members;
  const std::vector<double>& m = FieldMean();
  std::vector<double> s;
  if (stdev) {
    s.resize(static_cast<size_t>(nc));
    for (int c = 0; c < nc; ++c) s[static_cast<size_t>(c)] = SampleSd(x_.row(c), n);
  }
  const auto same = [](const GridGeometry& a, const GridGeometry& b) {
    return a.nx == b.nx && a.ny == b.ny && a.x0 == b.x0 && a.y0 == b.y0 && a.dx == b.dx && a.dy == b.dy;
  };
  if (!same(g, stencil_grid_) || stencils_.size() != static_cast<size_t>(g.size())) {  // once per output grid
    stencils_.clear();
    stencils_.reserve(static_cast<size_t>(g.size()));
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) stencils_.emplace_back(o_.grid, g.x(i), g.y(j));
    stencil_grid_ = g;
  }
  mean->resize(static_cast<size_t>(g.size()));
  if (stdev) stdev->resize(static_cast<size_t>(g.size()));
  for (size_t k = 0; k < stencils_.size(); ++k) {
    double z = stencils_[k].Of(m);
    if (o_.nonnegative) z = std::max(z, o_.ambient);
    (*mean)[k] = z;
    if (stdev) (*stdev)[k] = std::max(0.0, stencils_[k].Of(s));
  }
}

Eigen::Vector2d EnsembleEstimator::InfoTarget(const Eigen::Vector2d& from, double reach_m) const {
  const GridGeometry& g = o_.grid;
  const int nc = g.size(), n = o_.members;
  const double R = last_noise_std_ * last_noise_std_;
  // Theta anomalies, and their variances.
  Eigen::MatrixXd at(p_, n);
  Eigen::VectorXd vt(p_);
  for (int t = 0; t < p_; ++t) {
    const auto u = x_.row(nc + t);
    at.row(t) = (u.array() - u.mean()).matrix();
    vt(t) = at.row(t).squaredNorm() / (n - 1);
  }
  // Covariance of every field node with each theta row in one product (theta's anomalies sum to
  // zero, so the field rows need no centring for it); each node's variance from its own row.
  const Eigen::MatrixXd cov = x_.topRows(nc) * at.transpose() / (n - 1);
  const std::vector<double>& mean = FieldMean();
  double best = -1;
  Eigen::Vector2d target = from;
  for (int j = 1; j < g.ny - 1; ++j)
    for (int i = 1; i < g.nx - 1; ++i) {
      const int c = j * g.nx + i;
      const double s2 = (x_.row(c).array() - mean[static_cast<size_t>(c)]).square().sum() / (n - 1);
      if (!(s2 > 0)) continue;
      double info = 0.5 * std::log1p(s2 / R);
      for (int t = 0; t < p_; ++t) {
        if (!(vt(t) > 0)) continue;
        const double rho2 = cov(c, t) * cov(c, t) / (vt(t) * s2);
        info += -0.5 * std::log(std::max(1e-12, 1.0 - rho2 * s2 / (s2 + R)));
      }
      const Eigen::Vector2d p(g.x(i), g.y(j));
      const double score = info * std::exp(-(p - from).norm() / reach_m);
      if (score > best) {
        best = score;
        target = p;
      }
    }
  return target;
}

ThetaVec EnsembleEstimator::theta() const { return leak_identified() ? id_.front().leaky()->theta() : MembersTheta(); }

ThetaMat EnsembleEstimator::theta_covariance() const {
  return leak_identified() ? id_.front().leaky()->theta_covariance() : MembersThetaCovariance();
}

void EnsembleEstimator::AdoptLeakTheta() {
  const SourceEstimator& f = *id_.front().leaky();
  const ThetaVec th = f.theta();
  const ThetaMat cov = f.theta_covariance();
  // In the rows' own units: log D for lap (d log D = dD / D).
  Eigen::VectorXd mu(p_), s(p_);
  for (int t = 0; t < p_; ++t) {
    const bool lap = o_.terms[static_cast<size_t>(t)] == Term::kLap;
    s(t) = lap ? th(t) : 1.0;
    mu(t) = lap ? std::log(th(t)) : th(t);
  }
  Eigen::MatrixXd cu = s.cwiseInverse().asDiagonal() * cov * s.cwiseInverse().asDiagonal();
  const Eigen::LLT<Eigen::MatrixXd> llt(cu);
  if (llt.info() != Eigen::Success || !mu.allFinite()) return;
  const Eigen::MatrixXd l = llt.matrixL();
  const int nc = o_.grid.size();
  Eigen::VectorXd xi(p_);
  for (int m = 0; m < o_.members; ++m) {
    for (int t = 0; t < p_; ++t) xi(t) = rng_.Next();
    const Eigen::VectorXd u = mu + l * xi;
    for (int t = 0; t < p_; ++t) x_(nc + t, m) = u(t);
  }
}

void EnsembleEstimator::SourceDensity(const GridGeometry& g, std::vector<double>* out) const {
  out->clear();
  if (id_.empty()) return;
  const SourceEstimator& f = id_.front().leaky() ? *id_.front().leaky() : id_.front().leak();
  const double area = ((o_.grid.nx - 1) * o_.grid.dx) * ((o_.grid.ny - 1) * o_.grid.dy);
  out->assign(static_cast<size_t>(g.size()), 1.0 / area);
  if (!f.status().fitted) return;
  const Eigen::Vector4d r = f.release();
  const Eigen::Matrix2d c = f.place_covariance();
  if (!r.allFinite() || !(c(0, 0) > 0) || !(c(1, 1) > 0)) return;
  // The normal's mass in each node's cell (x and y's marginals), over the cell's area: a place
  // known to a millimetre still integrates to 1 over the nodes.
  const auto mass = [](double lo, double hi, double mu, double sd) {
    return 0.5 * (std::erfc((lo - mu) / (sd * M_SQRT2)) - std::erfc((hi - mu) / (sd * M_SQRT2)));
  };
  const double sx = std::sqrt(c(0, 0)), sy = std::sqrt(c(1, 1));
  std::vector<double> px(static_cast<size_t>(g.nx)), py(static_cast<size_t>(g.ny));
  for (int i = 0; i < g.nx; ++i)
    px[static_cast<size_t>(i)] = mass(g.x(i) - 0.5 * g.dx, g.x(i) + 0.5 * g.dx, r(1), sx) / g.dx;
  for (int j = 0; j < g.ny; ++j)
    py[static_cast<size_t>(j)] = mass(g.y(j) - 0.5 * g.dy, g.y(j) + 0.5 * g.dy, r(2), sy) / g.dy;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      (*out)[static_cast<size_t>(j * g.nx + i)] = px[static_cast<size_t>(i)] * py[static_cast<size_t>(j)];
}

std::string EnsembleEstimator::DisagreesWithThePuffFit() const {
  const ReleaseIdentifier& id = id_.front();
  if (id.model() != ReleaseIdentifier::Model::kPuff) return "";
  const ThetaVec a = MembersTheta(), b = id.puff().theta();
  const ThetaMat ca = MembersThetaCovariance(), cb = id.puff().theta_covariance();
  std::string why;
  for (int t = 0; t < p_; ++t) {
    const double sd = std::sqrt(std::max(ca(t, t) + cb(t, t), 0.0)), gap = std::abs(a(t) - b(t));
    if (!(gap > kAgreeSigmas * sd)) continue;
    char s[200];
    std::snprintf(s, sizeof s,
                  "theta %s of the members (%.3g) and of the release fit (%.3g) differ by %.1f of their "
                  "combined std",
                  TermName(o_.terms[static_cast<size_t>(t)]).c_str(), a(t), b(t), sd > 0 ? gap / sd : INFINITY);
    why += (why.empty() ? "" : "; ") + std::string(s);
  }
  return why;
}

ThetaVec EnsembleEstimator::MembersTheta() const {
  const int nc = o_.grid.size(), n = o_.members;
  ThetaVec th = ThetaVec::Zero(p_);
  for (int t = 0; t < p_; ++t) {
    for (int m = 0; m < n; ++m) th(t) += ToTheta(t, x_(nc + t, m));
    th(t) /= n;
  }
  return th;
}

std::string EnsembleEstimator::ConsistencyProblem() const {
  const Status& s = status_;
  if (s.judged == 0) return "";
  std::string why;
  auto add = [&](const std::string& w) { why += (why.empty() ? "" : "; ") + w; };
  // With a leak identified, theta and the map are the leak fit's, trusted on its own evidence (in and
  // out of sample); the members' innovations then say how well they follow it, not the estimate.
  const bool members = !leak_identified();
  const double refused = static_cast<double>(s.rejected_gate + s.readmitted) / static_cast<double>(s.judged);
  if (members && refused > kMaxRefusedShare) {
    char b[160];
    std::snprintf(b, sizeof b,
                  "its innovation gate refused %.0f %% of the readings (a consistent filter refuses almost none)",
                  100 * refused);
    add(b);
  }
  if (members && s.judged >= o_.nis_window && s.nis_all_mean > o_.divergence_nis) {
    char b[160];
    std::snprintf(b, sizeof b, "the last readings' innovations are %.1f times the variance it predicts",
                  s.nis_all_mean);
    add(b);
  }
  if (trail_.size() == static_cast<size_t>(kSettleSteps) + 1) {
    const ThetaMat cov = theta_covariance();
    for (int t = 0; t < p_; ++t) {
      const double moved = std::abs(trail_.back()[static_cast<size_t>(t)] - trail_.front()[static_cast<size_t>(t)]);
      const double sd = std::sqrt(std::max(cov(t, t), 0.0));
      if (moved > kSettleSigmas * sd && moved > 0) {
        char b[240];
        std::snprintf(b, sizeof b,
                      "theta %s has not settled: it moved by %.3g (%.1f of its std) over the last %d steps (the "
                      "field's parameters may be changing, which a constant theta cannot follow)",
                      TermName(o_.terms[static_cast<size_t>(t)]).c_str(), moved, sd > 0 ? moved / sd : INFINITY,
                      kSettleSteps);
        add(b);
      }
    }
  }
  if (!id_.empty()) {
    const std::string w = id_.front().Problem();
    if (!w.empty()) add(w);
    const std::string d = DisagreesWithThePuffFit();
    if (!d.empty()) add(d);
  }
  if (why.empty() || !members) return why;
  // A theta row whose spread is held at its floor: the std it reports is the floor's.
  const int nc = o_.grid.size(), n = o_.members;
  std::string floored;
  for (int t = 0; t < p_; ++t) {
    const Term term = o_.terms[static_cast<size_t>(t)];
    const double floor = term == Term::kLap ? o_.d_log_floor : term == Term::kZ ? o_.decay_floor_1_s : o_.v_floor_m_s;
    if (SampleSd(x_.row(nc + t), n) <= 1.01 * floor) floored += (floored.empty() ? "" : ", ") + TermName(term);
  }
  if (!floored.empty()) add("the spread of " + floored + " is held at its floor, so its std is not its error");
  return why;
}

ThetaMat EnsembleEstimator::MembersThetaCovariance() const {
  const int nc = o_.grid.size(), n = o_.members;
  const ThetaVec mean = MembersTheta();
  ThetaMat c = ThetaMat::Zero(p_, p_);
  ThetaVec d(p_);
  for (int m = 0; m < n; ++m) {
    for (int t = 0; t < p_; ++t) d(t) = ToTheta(t, x_(nc + t, m)) - mean(t);
    c += d * d.transpose();
  }
  return c / (n - 1);
}

}  // namespace coplan
