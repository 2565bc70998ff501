#include "coplan/rls.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "coplan/invalid.hpp"

namespace coplan {

bool RlsOptions::IsValid(size_t n, std::string* error) const {
  if (!(forgetting > 0 && forgetting <= 1)) return Invalid(error, "forgetting must be in (0, 1]");
  if (!(compensation >= 0 && compensation <= 1)) return Invalid(error, "compensation must be in [0, 1]");
  if (!prior_mean.empty() && prior_mean.size() != n) return Invalid(error, "prior_mean needs one value per term");
  if (!prior_std.empty() && prior_std.size() != n) return Invalid(error, "prior_std needs one value per term");
  for (double s : prior_std)
    if (!(s > 0)) return Invalid(error, "prior_std values must be > 0");
  if (warmup_steps < 1) return Invalid(error, "warmup_steps must be >= 1");
  if (robust_lag_rows < 0 || robust_lag_rows > 1000) return Invalid(error, "robust_lag_rows must be in [0, 1000]");
  if (!(min_equation_std > 0)) return Invalid(error, "min_equation_std must be > 0");
  if (n < 1 || n > static_cast<size_t>(kMaxTerms)) return Invalid(error, "between 1 and 8 terms are supported");
  return true;
}

RlsRow MakeRlsRow(const CenterEstimate& e, const std::vector<Term>& terms, double ts, bool trapezoid) {
  const int m = static_cast<int>(terms.size());
  RlsRow r;
  r.phi.resize(m);
  r.cov_phi.resize(m, m);
  r.cov_phi_y.resize(m);
  const LocalState now = e.Now(), prev = e.Prev();
  const double w_now = trapezoid ? 0.5 : 0.0, w_prev = trapezoid ? 0.5 : 1.0;
  r.y = e.q_now(0) - e.q_prev(0);
  // l = L x: (z, z_x, z_y, lap) of the current block, then of the previous block; y = (e0 - e6)' x.
  Eigen::Matrix<double, 8, 12> L = Eigen::Matrix<double, 8, 12>::Zero();
  for (int b = 0; b < 2; ++b) {
    L(4 * b + 0, 6 * b + 0) = 1;
    L(4 * b + 1, 6 * b + 1) = 1;
    L(4 * b + 2, 6 * b + 2) = 1;
    L(4 * b + 3, 6 * b + 3) = 1;
    L(4 * b + 3, 6 * b + 5) = 1;
  }
  Eigen::Matrix<double, 12, 1> a = Eigen::Matrix<double, 12, 1>::Zero();
  a(0) = 1;
  a(6) = -1;
  Eigen::Matrix<double, Eigen::Dynamic, 8, 0, kMaxTerms, 8> G(m, 8);
  for (int i = 0; i < m; ++i) {
    r.phi(i) = ts * (w_now * EvalTerm(terms[i], now) + w_prev * EvalTerm(terms[i], prev));
    const auto Jn = TermJacobian(terms[i], now);
    const auto Jp = TermJacobian(terms[i], prev);
    for (int c = 0; c < 4; ++c) {
      G(i, c) = ts * w_now * Jn[c];
      G(i, 4 + c) = ts * w_prev * Jp[c];
    }
  }
  const Eigen::Matrix<double, 8, 8> Pl = L * e.cov * L.transpose();
  const Eigen::Matrix<double, 8, 1> ply = L * e.cov * a;
  r.cov_phi = G * Pl * G.transpose();
  r.cov_phi_y = G * ply;
  r.var_y = a.dot(e.cov * a);
  return r;
}

Rls::Rls(const std::vector<Term>& terms, const RlsOptions& o) : terms_(terms), o_(o) {
  std::string why;
  if (!o.IsValid(terms.size(), &why)) throw std::invalid_argument("RLS: " + why);
  const int m = static_cast<int>(terms.size());
  A0_ = ThetaMat::Zero(m, m);
  b0_ = ThetaVec::Zero(m);
  for (int i = 0; i < m; ++i) {
    const double s = o.prior_std.empty() ? 1.0 : o.prior_std[i];
    A0_(i, i) = 1.0 / (s * s);
    b0_(i) = A0_(i, i) * (o.prior_mean.empty() ? 0.0 : o.prior_mean[i]);
  }
  A_ = A0_;
  b_ = b0_;
  C_ = ThetaMat::Zero(m, m);
  S_ = ThetaMat::Zero(m, m);
  scores_.assign(static_cast<size_t>(std::max(0, o.robust_lag_rows)), ThetaVec::Zero(m));
  c_ = ThetaVec::Zero(m);
  theta_ = ThetaVec::Zero(m);
  cov_ = ThetaMat::Zero(m, m);
  Solve();
}

void Rls::Update(const CenterEstimate& e, double ts_s, double shift_std_m) {
  if (!e.has_prev || e.step < o_.warmup_steps) {
    ++status_.skipped;
    return;
  }
  if (o_.stationary_rows_only && e.shift_m > std::max(o_.stationary_tolerance_m, kHeldStillSigmas * shift_std_m)) {
    ++status_.skipped_moving;
    return;
  }
  Update(MakeRlsRow(e, terms_, ts_s, o_.trapezoid));
}

void Rls::Update(const RlsRow& row) {
  if (!row.phi.allFinite() || !std::isfinite(row.y) || !row.cov_phi.allFinite() || !row.cov_phi_y.allFinite() ||
      !std::isfinite(row.var_y)) {
    ++status_.skipped;
    return;
  }
  const double lam = o_.forgetting;
  double w = 1.0;
  if (o_.weighted) {
    // (1) variance of the equation error y - phi' theta at the current theta-hat.
    double v = row.var_y + theta_.dot(row.cov_phi * theta_) - 2.0 * theta_.dot(row.cov_phi_y);
    v = std::max(v, o_.min_equation_std * o_.min_equation_std);
    w = 1.0 / v;
  }
  A_ = lam * A_ + (1.0 - lam) * A0_ + w * row.phi * row.phi.transpose();  // (2)
  b_ = lam * b_ + (1.0 - lam) * b0_ + w * row.phi * row.y;
  C_ = lam * C_ + w * row.cov_phi;  // (3)
  c_ = lam * c_ + w * row.cov_phi_y;
  ++status_.updates;
  Solve();
  // Score of this row at the updated theta-hat, and its Bartlett-weighted products with the last
  // L rows' scores (forgetting discounts them like the information).
  const ThetaVec u = w * row.phi * (row.y - row.phi.dot(theta_));
  if (!u.allFinite()) return;
  S_ = lam * S_ + u * u.transpose();
  const int L = static_cast<int>(scores_.size());
  for (int l = 1; l <= L && l <= rows_; ++l) {
    ThetaVec& v = scores_[static_cast<size_t>((rows_ - l) % L)];
    v *= lam;
    const double kappa = 1.0 - static_cast<double>(l) / (L + 1);
    S_ += kappa * (u * v.transpose() + v * u.transpose());
  }
  if (L > 0) scores_[static_cast<size_t>(rows_ % L)] = u;
  ++rows_;
}

ThetaMat Rls::robust_covariance() const {
  if (rows_ == 0) return cov_;
  // Without forgetting S is positive semi-definite (the Bartlett weights are a positive-definite
  // sequence); with forgetting nearly so. The prior's information keeps the sandwich positive.
  return cov_ * (A0_ + S_) * cov_;
}

bool Rls::AddPrior(const ThetaVec& theta, const ThetaMat& cov) {
  const Eigen::Index m = static_cast<Eigen::Index>(terms_.size());
  if (theta.size() != m || cov.rows() != m || cov.cols() != m || !theta.allFinite() || !cov.allFinite()) return false;
  if (!cov.isApprox(cov.transpose(), 1e-9)) return false;
  Eigen::LLT<ThetaMat> llt(cov);
  if (llt.info() != Eigen::Success) return false;
  const ThetaMat info = llt.solve(ThetaMat::Identity(m, m));
  A_ += info;
  b_ += info * theta;
  Solve();
  return true;
}

bool Rls::Adopt(const ThetaVec& theta, const ThetaMat& cov) {
  Rls fresh(terms_, o_);
  if (!fresh.AddPrior(theta, cov)) return false;
  fresh.status_ = status_;
  *this = std::move(fresh);
  return true;
}

void Rls::Solve() {
  // (4) with the compensation scaled back until A - alpha C keeps at least the prior's
  // information and kKeep of the raw information (smallest eigenvalues): where the regressor is
  // mostly noise the correction is unreliable, and a near-singular system would blow theta-hat up.
  constexpr double kKeep = 0.2;
  const double a0 = o_.compensation;
  const double alphas[] = {a0, 0.5 * a0, 0.25 * a0, 0.0};
  const double floor_eig =
      std::max(Eigen::SelfAdjointEigenSolver<ThetaMat>(A0_, Eigen::EigenvaluesOnly).eigenvalues()(0),
               kKeep * Eigen::SelfAdjointEigenSolver<ThetaMat>(A_, Eigen::EigenvaluesOnly).eigenvalues()(0));
  for (double alpha : alphas) {
    if (!o_.bias_compensation && alpha > 0) continue;
    const ThetaMat M = A_ - alpha * C_;
    if (alpha > 0) {
      const double mineig = Eigen::SelfAdjointEigenSolver<ThetaMat>(M, Eigen::EigenvaluesOnly).eigenvalues()(0);
      if (!(mineig > floor_eig)) {
        continue;
      }
    }
    Eigen::LLT<ThetaMat> llt(M);
    if (llt.info() != Eigen::Success) continue;
    theta_ = llt.solve(b_ - alpha * c_);
    cov_ = llt.solve(ThetaMat::Identity(A_.rows(), A_.cols()));
    if (alpha < a0 && o_.bias_compensation) ++status_.compensation_scaled;
    return;
  }
}

}  // namespace coplan
