#include "coplan/fisher.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace coplan {

FisherBound CramerRao(const Eigen::MatrixXd& weighted_jacobian) {
  const Eigen::Index p = weighted_jacobian.cols();
  FisherBound b;
  // Columns scaled to unit norm, so that the rank test does not depend on the parameters' units.
  Eigen::VectorXd scale = weighted_jacobian.colwise().norm().transpose();
  for (Eigen::Index j = 0; j < p; ++j)
    if (!(scale(j) > 0) || !std::isfinite(scale(j))) scale(j) = 1;
  const Eigen::MatrixXd js = weighted_jacobian * scale.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(js.transpose() * js);
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  const Eigen::MatrixXd& vec = eig.eigenvectors();
  const double top = p > 0 ? lambda(p - 1) : 0;
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(p, p);
  Eigen::VectorXd untold = Eigen::VectorXd::Zero(p);
  for (Eigen::Index i = 0; i < p; ++i) {
    if (top > 0 && lambda(i) > kFisherRankTol * top) {
      cov += vec.col(i) * vec.col(i).transpose() / lambda(i);
      ++b.rank;
    } else {
      untold += vec.col(i).cwiseAbs2();
    }
  }
  const double inf = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < p; ++j)
    if (untold(j) > kFisherUntoldWeight) {
      cov.row(j).setConstant(inf);
      cov.col(j).setConstant(inf);
    }
  b.covariance = scale.cwiseInverse().asDiagonal() * cov * scale.cwiseInverse().asDiagonal();
  b.stdev = b.covariance.diagonal().cwiseSqrt();
  return b;
}

}  // namespace coplan
