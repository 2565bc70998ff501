// Levenberg-Marquardt, one iteration at a time, for a least-squares problem given by its
// residuals (several parameter vectors evaluated in one call, so that the forward-difference
// Jacobian costs one pass over the data) and a box its parameters are clamped into.
//
// One iteration at u, damping lambda (kept between calls by the caller):
//  (1) r0 = r(u), J_j = (r(u + h_j e_j) - r0) / h_j                 (forward differences)
//  (2) A = J'J + lambda diag(max(J'J_jj, diag_floor)), g = J' r0    (Marquardt's scaling)
//  (3) step = -A^-1 g (LDL'); converged when the model's promised decrease
//      -(g' step + step' J'J step / 2) <= converged_rel * |r0|^2
//  (4) u' = clamp(u + step): accepted when |r(u')|^2 < |r0|^2 (lambda /= lambda_down), else
//      lambda *= lambda_up and (2) again, at most max_trials times.
// A Jacobian or SSR that is not finite raises lambda by lambda_up_not_finite and keeps u.
#pragma once
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace coplan {

struct LevenbergMarquardtOptions {
  int max_trials = 6;                // damped steps tried per iteration
  double lambda_up = 4;              // lambda *= this after a rejected step
  double lambda_up_not_finite = 10;  // lambda *= this when J or the SSR is not finite
  double lambda_down = 3;            // lambda /= this after an accepted step
  double lambda_min = 1e-9, lambda_max = 1e6;
  double diag_floor = 1e-12;     // floor of the scaling diagonal
  double converged_rel = 1e-10;  // (3): relative to the SSR
  bool IsValid(std::string* error) const;
};

struct LevenbergMarquardtSummary {
  double ssr = std::numeric_limits<double>::infinity();  // at the u returned
  bool accepted = false;                                 // u moved
  bool converged = false;                                // (3) held
  int trials = 0;                                        // damped steps evaluated
};

class LevenbergMarquardt {
 public:
  // r: one column of residuals per parameter vector of us (a non-finite residual makes its SSR
  // infinite).
  using Residuals = std::function<void(const std::vector<Eigen::VectorXd>& us, Eigen::MatrixXd* r)>;
  using Clamp = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;
  using DiffStep = std::function<double(int j)>;  // h_j

  // Throws std::invalid_argument with IsValid's reason.
  explicit LevenbergMarquardt(const LevenbergMarquardtOptions& o = {});
  // One iteration from *u with damping *lambda (both updated); jtj gets J'J at the u given
  // (untouched when J is not finite).
  LevenbergMarquardtSummary Iterate(const Residuals& residuals, const Clamp& clamp, const DiffStep& h,
                                    Eigen::VectorXd* u, double* lambda, Eigen::MatrixXd* jtj) const;
  // |r(u)|^2, infinite when not finite.
  static double Ssr(const Residuals& residuals, const Eigen::VectorXd& u);

 private:
  LevenbergMarquardtOptions o_;
};

}  // namespace coplan
