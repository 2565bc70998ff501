// The Cramer-Rao bound of parameters u from noisy readings y_k = h_k(u) + e_k, e_k independent
// N(0, s_k^2): the Fisher information is F = sum_k J_k' J_k / s_k^2 (J_k = dh_k / du), and every
// unbiased estimator of u has a covariance of at least F^-1. What the readings of a run can tell
// at best, whatever the estimator: the yardstick of "near the limit".
#pragma once
#include <Eigen/Core>

namespace coplan {

struct FisherBound {
  // F^-1 on the directions the readings tell; a parameter with weight on a direction they do not
  // tell (F singular there) has an infinite variance and its row and column are +inf.
  Eigen::MatrixXd covariance;
  Eigen::VectorXd stdev;  // sqrt(diag(covariance)); +inf for a parameter the readings cannot tell
  int rank = 0;           // directions told apart
};

// Directions whose information is below kFisherRankTol times the largest (after each column is
// scaled to unit norm) are not told: a Jacobian from finite differences of a truth solved to about
// 1e-6 carries no information below 1e-12 of its largest eigenvalue; 1e-10 leaves a margin.
constexpr double kFisherRankTol = 1e-10;
// A parameter with more than this share of its unit vector on untold directions is not told.
constexpr double kFisherUntoldWeight = 1e-6;

// weighted_jacobian: J_k / s_k, one row per reading, one column per parameter.
FisherBound CramerRao(const Eigen::MatrixXd& weighted_jacobian);

}  // namespace coplan
