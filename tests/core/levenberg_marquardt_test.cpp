// The Levenberg-Marquardt solver on its own: an exponential fit with a known answer, a box that
// holds, a non-finite problem that raises the damping, and options it refuses.
#include "coplan/levenberg_marquardt.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace coplan {
namespace {

// y = a exp(-b t) sampled without noise at t = 0..9: the minimum is (a, b) = (3, 0.4), SSR 0.
constexpr double kA = 3.0, kB = 0.4;
// Parameters to 1e-6 relative: the SSR at the minimum is ~1e-20 (round-off of 10 residuals).
constexpr double kParamTol = 1e-6;

void Residuals(const std::vector<Eigen::VectorXd>& us, Eigen::MatrixXd* r) {
  r->resize(10, static_cast<Eigen::Index>(us.size()));
  for (size_t s = 0; s < us.size(); ++s)
    for (int i = 0; i < 10; ++i)
      (*r)(i, static_cast<Eigen::Index>(s)) = kA * std::exp(-kB * i) - us[s](0) * std::exp(-us[s](1) * i);
}

Eigen::VectorXd NoBox(const Eigen::VectorXd& u) { return u; }
double Step(int) { return 1e-7; }

TEST(LevenbergMarquardt, FitsAnExponentialToItsKnownParameters) {
  const LevenbergMarquardt lm;
  Eigen::VectorXd u(2);
  u << 1.0, 1.0;
  double lambda = 1e-3;
  Eigen::MatrixXd jtj;
  LevenbergMarquardtSummary s;
  for (int it = 0; it < 100 && !s.converged; ++it) s = lm.Iterate(Residuals, NoBox, Step, &u, &lambda, &jtj);
  EXPECT_TRUE(s.converged);
  EXPECT_NEAR(u(0), kA, kA * kParamTol);
  EXPECT_NEAR(u(1), kB, kB * kParamTol);
  EXPECT_LT(s.ssr, 1e-12);
  EXPECT_EQ(jtj.rows(), 2);
}

TEST(LevenbergMarquardt, EveryAcceptedStepLowersTheSsrAndStaysInTheBox) {
  const LevenbergMarquardt lm;
  const auto box = [](const Eigen::VectorXd& v) {
    Eigen::VectorXd c = v;
    c(1) = std::min(std::max(c(1), 0.5), 2.0);  // b held in [0.5, 2]: the box excludes the truth 0.4
    return c;
  };
  Eigen::VectorXd u(2);
  u << 1.0, 1.5;
  double lambda = 1e-3, last = LevenbergMarquardt::Ssr(Residuals, u);
  Eigen::MatrixXd jtj;
  for (int it = 0; it < 50; ++it) {
    const auto s = lm.Iterate(Residuals, box, Step, &u, &lambda, &jtj);
    if (s.accepted) {
      EXPECT_LT(s.ssr, last);
    }
    EXPECT_GE(u(1), 0.5);
    EXPECT_LE(u(1), 2.0);
    last = s.ssr;
  }
  EXPECT_NEAR(u(1), 0.5, 1e-9);  // pressed against the bound nearest the truth
}

TEST(LevenbergMarquardt, ANonFiniteProblemKeepsTheParametersAndRaisesTheDamping) {
  const LevenbergMarquardt lm;
  const auto bad = [](const std::vector<Eigen::VectorXd>& us, Eigen::MatrixXd* r) {
    *r = Eigen::MatrixXd::Constant(3, static_cast<Eigen::Index>(us.size()), NAN);
  };
  Eigen::VectorXd u = Eigen::VectorXd::Ones(2);
  double lambda = 1e-3;
  Eigen::MatrixXd jtj;
  const auto s = lm.Iterate(bad, NoBox, Step, &u, &lambda, &jtj);
  EXPECT_FALSE(s.accepted);
  EXPECT_TRUE(std::isinf(s.ssr));
  EXPECT_EQ(u, Eigen::VectorXd::Ones(2));
  EXPECT_DOUBLE_EQ(lambda, 1e-2);
}

TEST(LevenbergMarquardt, RefusesOptionsThatCannotIterate) {
  std::string why;
  LevenbergMarquardtOptions o;
  EXPECT_TRUE(o.IsValid(&why));
  o.max_trials = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_trials"), std::string::npos);
  o = {};
  o.lambda_down = 1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(LevenbergMarquardt{o}, std::invalid_argument);
}

}  // namespace
}  // namespace coplan
