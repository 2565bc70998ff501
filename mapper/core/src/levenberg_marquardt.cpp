#include "coplan/levenberg_marquardt.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "coplan/invalid.hpp"

namespace coplan {

bool LevenbergMarquardtOptions::IsValid(std::string* error) const {
  if (max_trials < 1) return Invalid(error, "max_trials must be >= 1");
  if (!(lambda_up > 1) || !(lambda_up_not_finite > 1) || !(lambda_down > 1))
    return Invalid(error, "lambda_up, lambda_up_not_finite and lambda_down must be > 1");
  if (!(lambda_min > 0) || !(lambda_max >= lambda_min) || !std::isfinite(lambda_max))
    return Invalid(error, "need 0 < lambda_min <= lambda_max < inf");
  if (!(diag_floor > 0) || !(converged_rel >= 0)) return Invalid(error, "diag_floor must be > 0, converged_rel >= 0");
  return true;
}

LevenbergMarquardt::LevenbergMarquardt(const LevenbergMarquardtOptions& o) : o_(o) {
  std::string why;
  if (!o_.IsValid(&why)) throw std::invalid_argument("levenberg-marquardt: " + why);
}

double LevenbergMarquardt::Ssr(const Residuals& residuals, const Eigen::VectorXd& u) {
  Eigen::MatrixXd r;
  residuals({u}, &r);
  const double s = r.col(0).squaredNorm();
  return std::isfinite(s) ? s : std::numeric_limits<double>::infinity();
}

LevenbergMarquardtSummary LevenbergMarquardt::Iterate(const Residuals& residuals, const Clamp& clamp, const DiffStep& h,
                                                      Eigen::VectorXd* u, double* lambda, Eigen::MatrixXd* jtj) const {
  LevenbergMarquardtSummary sum;
  const int p = static_cast<int>(u->size());
  std::vector<Eigen::VectorXd> us(static_cast<size_t>(p + 1), *u);
  for (int j = 0; j < p; ++j) us[static_cast<size_t>(j + 1)](j) += h(j);
  Eigen::MatrixXd r;
  residuals(us, &r);  // (1)
  const Eigen::VectorXd r0 = r.col(0);
  const double ssr0 = r0.allFinite() ? r0.squaredNorm() : std::numeric_limits<double>::infinity();
  sum.ssr = ssr0;
  Eigen::MatrixXd J(r.rows(), p);
  for (int j = 0; j < p; ++j) J.col(j) = (r.col(j + 1) - r0) / h(j);
  if (!J.allFinite() || !std::isfinite(ssr0)) {
    *lambda = std::min(*lambda * o_.lambda_up_not_finite, o_.lambda_max);
    return sum;
  }
  *jtj = J.transpose() * J;
  const Eigen::VectorXd grad = J.transpose() * r0;
  for (int trial = 0; trial < o_.max_trials; ++trial) {
    Eigen::MatrixXd a = *jtj;  // (2)
    for (int j = 0; j < p; ++j) a(j, j) += *lambda * std::max((*jtj)(j, j), o_.diag_floor);
    const Eigen::VectorXd step = a.ldlt().solve(-grad);  // (3)
    if (!step.allFinite()) break;
    // Converged: the quadratic model promises no decrease worth a trial evaluation.
    const double promised = -(grad.dot(step) + 0.5 * step.dot(*jtj * step));
    if (promised <= o_.converged_rel * ssr0) {
      sum.converged = true;
      return sum;
    }
    const Eigen::VectorXd un = clamp(*u + step);  // (4)
    const double ssr = Ssr(residuals, un);
    ++sum.trials;
    if (ssr < ssr0) {
      *u = un;
      *lambda = std::max(*lambda / o_.lambda_down, o_.lambda_min);
      sum.ssr = ssr;
      sum.accepted = true;
      return sum;
    }
    *lambda = std::min(*lambda * o_.lambda_up, o_.lambda_max);
  }
  return sum;
}

}  // namespace coplan
