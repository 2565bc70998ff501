#include "coplan/baselines.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/SparseCore>

#include "coplan/invalid.hpp"

namespace coplan::baselines {
namespace {

double Phi(double r) { return r > 0 ? r * r * std::log(r) : 0.0; }

}  // namespace

StaticTps::StaticTps(std::vector<Eigen::Vector2d> positions, double smoothing) : p_(std::move(positions)) {
  const int n = static_cast<int>(p_.size());
  if (n < 3) throw std::invalid_argument("thin-plate spline: needs at least 3 positions");
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 3, n + 3);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) M(i, j) = Phi((p_[i] - p_[j]).norm());
    M(i, i) += smoothing;
    M(i, n) = M(n, i) = 1;
    M(i, n + 1) = M(n + 1, i) = p_[i].x();
    M(i, n + 2) = M(n + 2, i) = p_[i].y();
  }
  lu_.compute(M);
  coef_ = Eigen::VectorXd::Zero(n + 3);
}

void StaticTps::Fit(const std::vector<double>& values) {
  const int n = static_cast<int>(p_.size());
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n + 3);
  for (int i = 0; i < n; ++i) b(i) = values[static_cast<size_t>(i)];
  coef_ = lu_.solve(b);
}

double StaticTps::Evaluate(const Eigen::Vector2d& r) const {
  const int n = static_cast<int>(p_.size());
  double v = coef_(n) + coef_(n + 1) * r.x() + coef_(n + 2) * r.y();
  for (int i = 0; i < n; ++i) v += coef_(i) * Phi((r - p_[i]).norm());
  return v;
}

void StaticTps::EvaluateGrid(const GridGeometry& g, std::vector<double>* out) const {
  out->resize(static_cast<size_t>(g.size()));
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) (*out)[static_cast<size_t>(j) * g.nx + i] = Evaluate({g.x(i), g.y(j)});
}

bool GridKfOptions::IsValid(std::string* e) const {
  std::string why;
  if (!grid.IsValid(&why)) return Invalid(e, why);
  if (grid.nx > 61 || grid.ny > 61) return Invalid(e, "grid: at most 61 x 61 (the covariance is dense)");
  if (!(diffusivity >= 0) || !(decay >= 0)) return Invalid(e, "diffusivity and decay must be >= 0");
  if (!(ts_s > 0) || !(noise_std > 0) || !(prior_std > 0) || !(prior_length_m > 0) || !(process_std >= 0))
    return Invalid(e, "ts_s, noise_std, prior_std, prior_length_m must be > 0, process_std >= 0");
  return true;
}

GridKalmanFilter::GridKalmanFilter(const GridKfOptions& o) : o_(o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("grid Kalman filter: " + why);
  const GridGeometry& g = o.grid;
  const int mx = g.nx - 2, my = g.ny - 2, n = mx * my;
  auto id = [&](int i, int j) { return (j - 1) * mx + (i - 1); };  // interior node (i, j)
  // Stable explicit step for diffusion + drift + decay (same bound as the observer's).
  const double diff = 2 * o.diffusivity * (1 / (g.dx * g.dx) + 1 / (g.dy * g.dy));
  const double adv = std::abs(o.vx) / g.dx + std::abs(o.vy) / g.dy;
  const double rate = diff + adv + o.decay;
  substeps_ = rate > 0 ? std::max(1, static_cast<int>(std::ceil(o.ts_s * rate / 0.9))) : 1;
  const double dt = o.ts_s / substeps_;
  std::vector<Eigen::Triplet<double>> t;
  for (int j = 1; j <= my; ++j)
    for (int i = 1; i <= mx; ++i) {
      const int r = id(i, j);
      const double cx = o.diffusivity / (g.dx * g.dx), cy = o.diffusivity / (g.dy * g.dy);
      const double ax = o.vx / (2 * g.dx), ay = o.vy / (2 * g.dy);
      t.emplace_back(r, r, 1 - dt * (2 * cx + 2 * cy + o.decay));
      auto nb = [&](int ii, int jj, double w) {
        if (ii >= 1 && ii <= mx && jj >= 1 && jj <= my) t.emplace_back(r, id(ii, jj), dt * w);  // boundary: excess 0
      };
      nb(i - 1, j, cx + ax);
      nb(i + 1, j, cx - ax);
      nb(i, j - 1, cy + ay);
      nb(i, j + 1, cy - ay);
    }
  Eigen::SparseMatrix<double> A1(n, n);
  A1.setFromTriplets(t.begin(), t.end());
  A_ = A1;
  for (int s = 1; s < substeps_; ++s) A_ = (A1 * A_).pruned();
  x_ = Eigen::VectorXd::Zero(n);
  P_.resize(n, n);
  for (int a = 0; a < n; ++a) {
    const Eigen::Vector2d ra(g.x(a % mx + 1), g.y(a / mx + 1));
    for (int b = 0; b < n; ++b) {
      const Eigen::Vector2d rb(g.x(b % mx + 1), g.y(b / mx + 1));
      P_(a, b) =
          o.prior_std * o.prior_std * std::exp(-(ra - rb).squaredNorm() / (2 * o.prior_length_m * o.prior_length_m));
    }
    P_(a, a) += 1e-6 * o.prior_std * o.prior_std;  // keeps the prior numerically positive definite
  }
  tmp_.resize(n, n);
}

void GridKalmanFilter::Update(const Eigen::Vector2d& r, double z) {
  const GridGeometry& g = o_.grid;
  const int mx = g.nx - 2;
  const double fx = (r.x() - g.x0) / g.dx, fy = (r.y() - g.y0) / g.dy;
  const int i0 = std::clamp(static_cast<int>(std::floor(fx)), 0, g.nx - 2);
  const int j0 = std::clamp(static_cast<int>(std::floor(fy)), 0, g.ny - 2);
  const double u = std::clamp(fx - i0, 0.0, 1.0), v = std::clamp(fy - j0, 0.0, 1.0);
  int idx[4];
  double w[4];
  int m = 0;
  const int ci[4] = {i0, i0 + 1, i0, i0 + 1}, cj[4] = {j0, j0, j0 + 1, j0 + 1};
  const double cw[4] = {(1 - u) * (1 - v), u * (1 - v), (1 - u) * v, u * v};
  for (int c = 0; c < 4; ++c) {
    if (ci[c] < 1 || ci[c] > g.nx - 2 || cj[c] < 1 || cj[c] > g.ny - 2) continue;  // boundary node: known 0
    idx[m] = (cj[c] - 1) * mx + (ci[c] - 1);
    w[m++] = cw[c];
  }
  if (m == 0) return;
  Eigen::VectorXd Ph = Eigen::VectorXd::Zero(x_.size());
  double hx = 0;
  for (int c = 0; c < m; ++c) {
    Ph += w[c] * P_.col(idx[c]);
    hx += w[c] * x_(idx[c]);
  }
  double s = o_.noise_std * o_.noise_std;
  for (int c = 0; c < m; ++c) s += w[c] * Ph(idx[c]);
  const Eigen::VectorXd K = Ph / s;
  x_ += K * ((z - o_.ambient) - hx);
  P_.noalias() -= K * Ph.transpose();
}

void GridKalmanFilter::Step(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& readings) {
  if (!first_) {  // predict to this step (the prior is the state at the first step)
    x_ = A_ * x_;
    tmp_.noalias() = A_ * P_;
    P_.noalias() = A_ * tmp_.transpose();
    P_.diagonal().array() += o_.process_std * o_.process_std;
  }
  first_ = false;
  for (size_t i = 0; i < positions.size() && i < readings.size(); ++i)
    if (positions[i].allFinite() && std::isfinite(readings[i])) Update(positions[i], readings[i]);
  tmp_ = 0.5 * (P_ + P_.transpose());
  P_.swap(tmp_);
}

void GridKalmanFilter::Map(std::vector<double>* out) const {
  const GridGeometry& g = o_.grid;
  const int mx = g.nx - 2;
  out->assign(static_cast<size_t>(g.size()), o_.ambient);
  for (int j = 1; j < g.ny - 1; ++j)
    for (int i = 1; i < g.nx - 1; ++i)
      (*out)[static_cast<size_t>(j) * g.nx + i] = o_.ambient + x_((j - 1) * mx + (i - 1));
}

bool GpOptions::IsValid(std::string* e) const {
  if (!(length_space_m > 0) || !(length_time_s > 0) || !(signal_std > 0) || !(noise_std > 0))
    return Invalid(e, "length_space_m, length_time_s, signal_std and noise_std must be > 0");
  if (capacity < 1) return Invalid(e, "capacity must be >= 1");
  if (fit_window < 8) return Invalid(e, "fit_window must be >= 8");
  return true;
}

SpaceTimeGp::SpaceTimeGp(const GpOptions& o) : o_(o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("Gaussian process: " + why);
  L_ = Eigen::MatrixXd::Zero(o.capacity, o.capacity);
  y_ = Eigen::VectorXd::Zero(o.capacity);
  alpha_ = Eigen::VectorXd::Zero(o.capacity);
  x_.reserve(static_cast<size_t>(o.capacity));
}

double SpaceTimeGp::Kernel(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double ls, double lt, double sf) const {
  const double ds = (a.head<2>() - b.head<2>()).squaredNorm() / (ls * ls);
  const double dt = (a.z() - b.z()) * (a.z() - b.z()) / (lt * lt);
  return sf * sf * std::exp(-0.5 * (ds + dt));
}

double SpaceTimeGp::Kernel(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  return Kernel(a, b, o_.length_space_m, o_.length_time_s, o_.signal_std);
}

double SpaceTimeGp::LogMarginalLikelihood(int first, double ls, double lt, double sf) const {
  const int n = n_ - first;
  if (n <= 0) return 0;
  Eigen::MatrixXd K(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < i; ++j)
      K(i, j) = K(j, i) = Kernel(x_[static_cast<size_t>(first + i)], x_[static_cast<size_t>(first + j)], ls, lt, sf);
    K(i, i) = sf * sf + o_.noise_std * o_.noise_std;
  }
  Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const Eigen::VectorXd y = y_.segment(first, n);
  const Eigen::VectorXd a = llt.solve(y);
  const double logdet = 2 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  return -0.5 * y.dot(a) - 0.5 * logdet - 0.5 * n * std::log(2 * 3.14159265358979323846);
}

double SpaceTimeGp::FitHyperparameters() {
  const int first = std::max(0, n_ - o_.fit_window);
  double best = LogMarginalLikelihood(first, o_.length_space_m, o_.length_time_s, o_.signal_std);
  double ls = o_.length_space_m, lt = o_.length_time_s, sf = o_.signal_std;
  // The data's own scale sets the signal std grid.
  const Eigen::VectorXd y = y_.segment(first, n_ - first);
  const double scale = std::max(std::sqrt(y.squaredNorm() / std::max<Eigen::Index>(1, y.size())), 1e-6);
  for (double l_s : {0.1, 0.15, 0.25, 0.4, 0.6, 1.0})
    for (double l_t : {10.0, 30.0, 100.0, 300.0, 1000.0})
      for (double f : {0.5, 1.0, 2.0, 4.0}) {
        const double v = LogMarginalLikelihood(first, l_s, l_t, f * scale);
        if (v > best) {
          best = v;
          ls = l_s;
          lt = l_t;
          sf = f * scale;
        }
      }
  o_.length_space_m = ls;
  o_.length_time_s = lt;
  o_.signal_std = sf;
  Refactor();
  return best;
}

void SpaceTimeGp::Refactor() {
  Eigen::MatrixXd K(n_, n_);
  for (int i = 0; i < n_; ++i) {
    for (int j = 0; j < i; ++j) K(i, j) = Kernel(x_[static_cast<size_t>(i)], x_[static_cast<size_t>(j)]);
    K(i, i) = o_.signal_std * o_.signal_std + o_.noise_std * o_.noise_std;
  }
  Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success) return;  // keeps the old factor (it was positive definite)
  L_.topLeftCorner(n_, n_) = llt.matrixL();
}

bool SpaceTimeGp::Add(const Eigen::Vector2d& r, double t, double z) {
  if (n_ >= o_.capacity || !r.allFinite() || !std::isfinite(t) || !std::isfinite(z)) return false;
  const Eigen::Vector3d p(r.x(), r.y(), t);
  // New row of the Cholesky factor: L l = k, d = sqrt(k_nn - l'l).
  Eigen::VectorXd k(n_);
  for (int i = 0; i < n_; ++i) k(i) = Kernel(x_[static_cast<size_t>(i)], p);
  if (n_ > 0) L_.topLeftCorner(n_, n_).triangularView<Eigen::Lower>().solveInPlace(k);
  const double kk = Kernel(p, p) + o_.noise_std * o_.noise_std;
  const double d2 = kk - (n_ > 0 ? k.squaredNorm() : 0.0);
  const double d = std::sqrt(std::max(d2, 1e-12 * kk));
  if (n_ > 0) L_.row(n_).head(n_) = k.transpose();
  L_(n_, n_) = d;
  x_.push_back(p);
  y_(n_) = z - o_.ambient;
  ++n_;
  return true;
}

void SpaceTimeGp::Solve() {
  if (n_ == 0) return;
  auto L = L_.topLeftCorner(n_, n_).triangularView<Eigen::Lower>();
  Eigen::VectorXd a = y_.head(n_);
  L.solveInPlace(a);
  L.transpose().solveInPlace(a);
  alpha_.head(n_) = a;
}

double SpaceTimeGp::Predict(const Eigen::Vector2d& r, double t) const {
  const Eigen::Vector3d p(r.x(), r.y(), t);
  double v = 0;
  for (int i = 0; i < n_; ++i) v += Kernel(x_[static_cast<size_t>(i)], p) * alpha_(i);
  // An excess over ambient cannot be negative: the fitted GP's map is clipped there.
  return o_.ambient + (o_.nonnegative ? std::max(0.0, v) : v);
}

void SpaceTimeGp::PredictGrid(const GridGeometry& g, double t, std::vector<double>* out) const {
  out->resize(static_cast<size_t>(g.size()));
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) (*out)[static_cast<size_t>(j) * g.nx + i] = Predict({g.x(i), g.y(j)}, t);
}

void ResampleBilinear(const GridGeometry& from, const std::vector<double>& v, const GridGeometry& to,
                      std::vector<double>* out) {
  out->resize(static_cast<size_t>(to.size()));
  for (int j = 0; j < to.ny; ++j)
    for (int i = 0; i < to.nx; ++i) {
      const double fx = std::clamp((to.x(i) - from.x0) / from.dx, 0.0, from.nx - 1.0);
      const double fy = std::clamp((to.y(j) - from.y0) / from.dy, 0.0, from.ny - 1.0);
      const int i0 = std::min(static_cast<int>(fx), from.nx - 2), j0 = std::min(static_cast<int>(fy), from.ny - 2);
      const double u = fx - i0, w = fy - j0;
      auto at = [&](int a, int b) { return v[static_cast<size_t>(b) * from.nx + a]; };
      (*out)[static_cast<size_t>(j) * to.nx + i] = (1 - u) * (1 - w) * at(i0, j0) + u * (1 - w) * at(i0 + 1, j0) +
                                                   (1 - u) * w * at(i0, j0 + 1) + u * w * at(i0 + 1, j0 + 1);
    }
}

}  // namespace coplan::baselines
