// The Cramer-Rao bound from a Jacobian (common/core fisher.hpp).
#include "coplan/fisher.hpp"

#include <cmath>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace coplan {
namespace {

// A straight line y = a + b x read at 5 places with noise s: the bound is s^2 (X'X)^-1 exactly.
TEST(Fisher, ALineFitsBoundIsTheLeastSquaresCovariance) {
  const double s = 0.5;
  Eigen::MatrixXd x(5, 2);
  x << 1, -2, 1, -1, 1, 0, 1, 1, 1, 3;
  const FisherBound b = CramerRao(x / s);
  const Eigen::MatrixXd expected = s * s * (x.transpose() * x).inverse();
  EXPECT_EQ(b.rank, 2);
  // Round-off of a 2 x 2 eigen-decomposition, far below any figure printed.
  constexpr double kRoundOff = 1e-12;
  EXPECT_NEAR(b.covariance(0, 0), expected(0, 0), kRoundOff);
  EXPECT_NEAR(b.covariance(0, 1), expected(0, 1), kRoundOff);
  EXPECT_NEAR(b.covariance(1, 1), expected(1, 1), kRoundOff);
  EXPECT_NEAR(b.stdev(1), std::sqrt(expected(1, 1)), kRoundOff);
}

// Units do not decide what is told: a column a million times larger gives the same bound scaled.
TEST(Fisher, TheBoundFollowsTheParametersUnits) {
  Eigen::MatrixXd x(4, 2);
  x << 1, 0.2, 0.5, 1, -1, 0.3, 0.1, -2;
  Eigen::MatrixXd y = x;
  y.col(1) *= 1e6;
  const FisherBound a = CramerRao(x), b = CramerRao(y);
  EXPECT_EQ(b.rank, 2);
  EXPECT_NEAR(b.stdev(1) * 1e6, a.stdev(1), 1e-9 * a.stdev(1));
  EXPECT_NEAR(b.stdev(0), a.stdev(0), 1e-9 * a.stdev(0));
}

// Two parameters the readings see only as their sum (D and a rate that trade off) are not told
// apart: both infinite; a third seen on its own keeps a finite bound.
TEST(Fisher, ParametersSeenOnlyTogetherAreUntold) {
  Eigen::MatrixXd x(6, 3);
  for (int k = 0; k < 6; ++k) x.row(k) << 1.0 + k, 2.0 * (1.0 + k), std::cos(k);
  const FisherBound b = CramerRao(x);
  EXPECT_EQ(b.rank, 2);
  EXPECT_TRUE(std::isinf(b.stdev(0)));
  EXPECT_TRUE(std::isinf(b.stdev(1)));
  // The third column is not orthogonal to the first two, so its bound is that of a two-column
  // fit of (the told combination, it): finite and at least its own 1 / |column|.
  EXPECT_TRUE(std::isfinite(b.stdev(2)));
  EXPECT_GE(b.stdev(2), 1 / x.col(2).norm());
  const FisherBound none = CramerRao(Eigen::MatrixXd::Zero(3, 2));
  EXPECT_EQ(none.rank, 0);
  EXPECT_TRUE(std::isinf(none.stdev(0)));
}

}  // namespace
}  // namespace coplan
