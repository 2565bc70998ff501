// Recursive least squares identification of the PDE coefficients (You & Wu, eq. 8),
// with the known leading 1 of Theta moved to the left side:
//   y(k) = z-hat(r_c^k, k) - z-hat(r_c^k, k-1) = ts * phi(q-hat(r_c^k, k-1))' theta + h(k).
//
// Errors in variables: the regressor is itself a filter estimate, so plain RLS is biased
// toward zero. This is a weighted, bias-compensated RLS (Zheng, "Bias-compensated RLS",
// and Stoica & Söderström's errors-in-variables analysis) in information form:
//   (1) w  = 1 / (var_y + theta' S_phi theta - 2 theta' s_phiy)   equation-error variance
//   (2) A  = lam A + (1-lam) A0 + w phi phi'     b = lam b + (1-lam) b0 + w phi y
//   (3) C  = lam C + w S_phi                      c = lam c + w s_phiy
//   (4) theta = (A - C)^-1 (b - c)
// where S_phi = Cov(regressor error) and s_phiy = Cov(regressor error, y error) come from the
// cooperative filter's covariance. Stabilised forgetting toward the prior (A0, b0) keeps the
// covariance bounded by the prior's when excitation is poor. If A - C is not safely positive
// definite (too little signal to subtract the noise), the compensation is scaled back and
// the event counted.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "coplan/cooperative_kf.hpp"
#include "coplan/terms.hpp"

namespace coplan {

struct RlsOptions {
  double forgetting = 1.0;        // lambda in (0,1]; 1 = no forgetting
  bool bias_compensation = true;  // errors-in-variables correction
  // Fraction of the filter-reported regressor noise subtracted, in [0,1] (the filter's
  // covariance is conservative: full compensation overshoots; docs/NOTES.md, defaults).
  double compensation = 0.5;
  // Use only rows where the formation held still between k-1 and k: then z-hat(k) - z-hat(k-1)
  // does not carry (grad z error) . Delta, which with four agents dominates the signal.
  // A step counts as held still when the centre moved at most the larger of this and
  // kHeldStillSigmas times the shift's std from the positions' reported noise (robots).
  bool stationary_rows_only = true;
  double stationary_tolerance_m = 1e-9;
  bool weighted = true;            // weight each row by its equation-error variance
  std::vector<double> prior_mean;  // theta_0 (empty = zeros)
  std::vector<double> prior_std;   // per term (empty = 1.0 each, term units)
  int warmup_steps = 5;            // filter steps before the first update
  bool trapezoid = true;           // regressor: mean of phi at k and k-1 (false = phi at k-1, eq. 7)
  double min_equation_std = 1e-3;  // floor of sqrt(var) in (1), field units
  // Rows whose residuals are taken as correlated with each other in robust_covariance() (Bartlett
  // kernel over this many rows; 0 = rows independent, robust_covariance() = covariance()).
  int robust_lag_rows = 24;
  bool IsValid(size_t n_terms, std::string* error) const;
};

// A shift whose per-axis std is s has a norm beyond 3.5 s with probability exp(-3.5^2 / 2) =
// 0.2 % (Rayleigh): a held-still step that noisy poses make look moving is rarely dropped, and a
// formation's move (several centimetres at least) is not taken for one held still.
constexpr double kHeldStillSigmas = 3.5;

struct RlsRow {
  ThetaVec phi;  // ts * phi_i at (r_c^k, k-1)
  double y = 0;  // z-hat(k) - z-hat(k-1)
  ThetaMat cov_phi;
  ThetaVec cov_phi_y;
  double var_y = 0;
};

// Builds the regression row and its error covariances from a filter estimate. Euler (eq. 7):
// phi at k-1; trapezoid: the mean of phi at k and k-1 (second-order in ts, removes the O(ts)
// bias of the forward difference).
RlsRow MakeRlsRow(const CenterEstimate& e, const std::vector<Term>& terms, double ts_s, bool trapezoid);

struct RlsStatus {
  long long updates = 0;
  long long skipped = 0;         // warm-up, non-finite rows
  long long skipped_moving = 0;  // rows where the formation moved (stationary_rows_only)
  long long compensation_scaled = 0;
};

class Rls {
 public:
  Rls(const std::vector<Term>& terms, const RlsOptions& o);
  void Update(const RlsRow& row);
  // Convenience: one filter estimate (skips the first steps, e.step < warmup_steps).
  // shift_std_m: the per-axis std of e's centre shift from its positions' noise (0: exact).
  void Update(const CenterEstimate& e, double ts_s, double shift_std_m = 0);
  const ThetaVec& theta() const { return theta_; }
  // Takes another identifier's estimate as information of its own (a share that rejoins a
  // formation adopts its neighbours' theta-hat: its own rows start afresh): adds cov^-1 to the
  // information and cov^-1 theta to its vector. False, and nothing changed, unless theta is
  // finite, of this size, and cov symmetric positive definite.
  bool AddPrior(const ThetaVec& theta, const ThetaMat& cov);
  // Replaces this identifier's rows by another's estimate (its prior plus AddPrior): a share that
  // rejoins takes its formation's identifier, which already holds the rows of the steps since
  // the share came back. The status counts stay this identifier's. Refused as AddPrior is.
  bool Adopt(const ThetaVec& theta, const ThetaMat& cov);
  // Covariance of theta-hat (inverse of the compensated information).
  const ThetaMat& covariance() const { return cov_; }
  // Covariance of theta-hat robust to correlated rows (smoothed rows are): the sandwich
  // cov (A0 + S) cov, S = sum_k sum_|l|<=L (1 - |l|/(L+1)) u_k u_{k-l}', u_k = w_k phi_k r_k the row's
  // score with its residual r_k = y_k - phi_k' theta-hat(k) (Newey-West). With independent,
  // correctly weighted rows S ~ sum w phi phi' and this is covariance().
  ThetaMat robust_covariance() const;
  // Information matrix R^-1(k) of eq. 8 (the Lyapunov function's weight).
  const ThetaMat& information() const { return A_; }
  const RlsStatus& status() const { return status_; }
  size_t size() const { return terms_.size(); }

 private:
  void Solve();
  std::vector<Term> terms_;
  RlsOptions o_;
  ThetaMat A0_, A_, C_, cov_, S_;
  std::vector<ThetaVec> scores_;  // ring of the last robust_lag_rows scores u_k (allocated once)
  long long rows_ = 0;
  ThetaVec b0_, b_, c_, theta_;
  RlsStatus status_;
};

}  // namespace coplan
