#include "coplan/rls.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "coplan/sensor.hpp"

namespace coplan {
namespace {

RlsRow Row(const std::vector<double>& phi, double y, double var_phi = 0.0, double var_y = 1.0) {
  RlsRow r;
  const int m = static_cast<int>(phi.size());
  r.phi.resize(m);
  for (int i = 0; i < m; ++i) r.phi(i) = phi[i];
  r.y = y;
  r.cov_phi = ThetaMat::Identity(m, m) * var_phi;
  r.cov_phi_y = ThetaVec::Zero(m);
  r.var_y = var_y;
  return r;
}

TEST(Rls, ExactLinearDataGivesExactParameters) {
  const std::vector<Term> terms = {Term::kLap, Term::kZx, Term::kZy};
  RlsOptions o;
  o.prior_std = {1e3, 1e3, 1e3};  // weak prior: its pull is ~1e-6 of the data's information
  Rls rls(terms, o);
  const double th[] = {0.004, -0.003, 0.002};
  GaussianStream g(5);
  for (int k = 0; k < 200; ++k) {
    const std::vector<double> phi = {100 * g.Next(), 50 * g.Next(), 50 * g.Next()};
    rls.Update(Row(phi, th[0] * phi[0] + th[1] * phi[1] + th[2] * phi[2]));
  }
  constexpr double kTol = 1e-9;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(rls.theta()(i), th[i], kTol);
}

// A rejoining share takes another identifier's estimate: added as information (AddPrior) to no
// rows of its own (a weak prior) it reports that estimate and its covariance, and its own rows then
// combine with it as with the other's rows; Adopt replaces whatever rows it had; bad estimates are
// refused and change nothing.
TEST(Rls, AnAdoptedEstimateIsTakenAsInformationAndBadOnesAreRefused) {
  const std::vector<Term> terms = {Term::kLap, Term::kZx};
  RlsOptions o;
  o.prior_std = {1e3, 1e3};  // weak prior: its pull is ~1e-6 of the adopted information
  o.bias_compensation = false;
  const double th[] = {0.004, -0.003};
  // Reference: one identifier over all 200 rows; the rejoiner adopts the first 100's estimate.
  Rls all(terms, o), first(terms, o), rejoiner(terms, o);
  GaussianStream g(9);
  std::vector<RlsRow> rows;
  for (int k = 0; k < 200; ++k) {
    const std::vector<double> phi = {100 * g.Next(), 50 * g.Next()};
    rows.push_back(Row(phi, th[0] * phi[0] + th[1] * phi[1] + 1e-4 * g.Next(), 0.0, 1e-8));
  }
  for (int k = 0; k < 200; ++k) all.Update(rows[k]);
  for (int k = 0; k < 100; ++k) first.Update(rows[k]);
  ASSERT_TRUE(rejoiner.AddPrior(first.theta(), first.covariance()));
  constexpr double kRel = 1e-6;  // the weak prior's share of the information
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(rejoiner.theta()(i), first.theta()(i), kRel * std::abs(first.theta()(i)));
    EXPECT_NEAR(rejoiner.covariance()(i, i), first.covariance()(i, i), kRel * first.covariance()(i, i));
  }
  for (int k = 100; k < 200; ++k) rejoiner.Update(rows[k]);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(rejoiner.theta()(i), all.theta()(i), 1e-3 * std::abs(all.theta()(i)));
  // Adopt replaces the rows: a share with rows of its own takes the other's estimate as it is.
  Rls taker(terms, o);
  for (int k = 150; k < 200; ++k) taker.Update(rows[k]);
  ASSERT_TRUE(taker.Adopt(first.theta(), first.covariance()));
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(taker.theta()(i), first.theta()(i), kRel * std::abs(first.theta()(i)));
  EXPECT_EQ(taker.status().updates, 50);  // its counts stay its own
  const ThetaVec before = rejoiner.theta();
  ThetaMat bad = first.covariance();
  bad(0, 0) = -1;
  EXPECT_FALSE(rejoiner.AddPrior(first.theta(), bad));
  EXPECT_FALSE(rejoiner.AddPrior(ThetaVec::Constant(2, NAN), first.covariance()));
  EXPECT_FALSE(rejoiner.AddPrior(ThetaVec::Zero(3), ThetaMat::Identity(3, 3)));
  EXPECT_EQ(rejoiner.theta(), before);
}

TEST(Rls, BiasCompensationRemovesTheErrorsInVariablesBias) {
  // y = theta * phi_true + e, regressor observed with noise of known variance:
  // plain LS converges to theta * var(phi)/(var(phi)+var(noise)) = theta/2 here.
  const double theta = 0.004, sphi = 1000.0, snoise = 1000.0, sy = 0.5;
  RlsOptions plain;
  plain.bias_compensation = false;
  RlsOptions bc;
  bc.compensation = 1.0;
  Rls a({Term::kLap}, plain), b({Term::kLap}, bc);
  GaussianStream g(9);
  for (int k = 0; k < 20000; ++k) {
    const double phi = sphi * g.Next();
    const double y = theta * phi + sy * g.Next();
    const double obs = phi + snoise * g.Next();
    a.Update(Row({obs}, y, snoise * snoise, sy * sy));
    b.Update(Row({obs}, y, snoise * snoise, sy * sy));
  }
  // Plain RLS is biased by about half; the compensated estimate is within 5 % (sampling error
  // of 2e4 rows with this noise is ~1 %).
  EXPECT_NEAR(a.theta()(0), theta / 2, 0.1 * theta);
  EXPECT_NEAR(b.theta()(0), theta, 0.05 * theta);
  EXPECT_GT(std::abs(a.theta()(0) - theta), 5 * std::abs(b.theta()(0) - theta));
}

TEST(Rls, CovarianceStaysBoundedByThePriorUnderForgettingWithoutExcitation) {
  RlsOptions o;
  o.forgetting = 0.95;
  o.prior_std = {0.01};
  Rls rls({Term::kLap}, o);
  for (int k = 0; k < 2000; ++k) rls.Update(Row({0.0}, 0.0));
  EXPECT_LE(rls.covariance()(0, 0), 0.01 * 0.01 * (1 + 1e-12));
  EXPECT_TRUE(rls.theta().allFinite());
}

TEST(Rls, ParameterLyapunovTermNeverIncreasesOnExactData) {
  // V_theta(k) = dTheta' R^-1(k) dTheta is non-increasing for exact rows (eq. 8, lambda = 1).
  RlsOptions o;
  o.weighted = false;
  o.bias_compensation = false;
  Rls rls({Term::kLap, Term::kZx}, o);
  const double th[] = {0.004, -0.003};
  GaussianStream g(2);
  double prev = 1e300;
  for (int k = 0; k < 300; ++k) {
    const std::vector<double> phi = {10 * g.Next(), 5 * g.Next()};
    rls.Update(Row(phi, th[0] * phi[0] + th[1] * phi[1]));
    ThetaVec d(2);
    d << th[0] - rls.theta()(0), th[1] - rls.theta()(1);
    const double v = d.dot(rls.information() * d);
    EXPECT_LE(v, prev * (1 + 1e-9) + 1e-18) << "step " << k;
    prev = v;
  }
}

TEST(Rls, NonFiniteRowsAreSkipped) {
  Rls rls({Term::kLap}, RlsOptions{});
  rls.Update(Row({std::nan("")}, 1.0));
  EXPECT_EQ(rls.status().skipped, 1);
  EXPECT_EQ(rls.status().updates, 0);
}

// Spread of theta-hat over replications against the std the identifier reports, on rows whose
// equation errors are independent and on rows whose errors are AR(1) with rho = 0.9 (as smoothed
// rows are): the plain covariance then understates the spread by about sqrt((1+rho)/(1-rho)) = 4.4;
// the robust one (Bartlett kernel over 24 rows) must not.
struct Spread {
  double rms_error = 0, plain_std = 0, robust_std = 0;
};
Spread MonteCarlo(double rho, int lag_rows) {
  constexpr int kRuns = 200, kRows = 600;
  const double theta = 0.004, sy = 2.0;
  RlsOptions o;
  o.bias_compensation = false;
  o.robust_lag_rows = lag_rows;
  GaussianStream g(21);
  Spread s;
  for (int run = 0; run < kRuns; ++run) {
    Rls rls({Term::kLap}, o);
    double e = sy * g.Next();
    for (int k = 0; k < kRows; ++k) {
      const double phi = 500.0 * (1.0 + 0.5 * g.Next());
      rls.Update(Row({phi}, theta * phi + e, 0.0, sy * sy));
      e = rho * e + std::sqrt(1 - rho * rho) * sy * g.Next();  // stationary: var e = sy^2
    }
    const double d = rls.theta()(0) - theta;
    s.rms_error += d * d / kRuns;
    s.plain_std += std::sqrt(rls.covariance()(0, 0)) / kRuns;
    s.robust_std += std::sqrt(rls.robust_covariance()(0, 0)) / kRuns;
  }
  s.rms_error = std::sqrt(s.rms_error);
  return s;
}

TEST(Rls, RobustCovarianceFollowsTheSpreadOfCorrelatedRows) {
  // 200 replications: the RMS error itself is known to ~5 %. The Bartlett kernel over 24 rows
  // captures 1 + 2 sum_l (1 - l/25) 0.9^l = 12.3 of the long-run variance factor (1+rho)/(1-rho) = 19,
  // so for rho = 0.9 RMS / robust std is expected near sqrt(19 / 12.3) = 1.24 (measured 1.31; 0.99
  // for independent rows, where the plain std gives 0.97). Hence the band [0.7, 1.5].
  constexpr double kLow = 0.7, kHigh = 1.5;
  const Spread iid = MonteCarlo(0.0, 24), ar = MonteCarlo(0.9, 24), ar0 = MonteCarlo(0.9, 0);
  EXPECT_GT(iid.rms_error / iid.plain_std, kLow);
  EXPECT_LT(iid.rms_error / iid.plain_std, kHigh);
  EXPECT_GT(iid.rms_error / iid.robust_std, kLow);
  EXPECT_LT(iid.rms_error / iid.robust_std, kHigh);
  EXPECT_GT(ar.rms_error / ar.plain_std, 3.0);  // the plain std is ~4x optimistic
  EXPECT_GT(ar.rms_error / ar.robust_std, kLow);
  EXPECT_LT(ar.rms_error / ar.robust_std, kHigh);
  // Without a lag the robust covariance is the independent-rows one.
  EXPECT_NEAR(ar0.robust_std / ar0.plain_std, 1.0, 0.1);
}

}  // namespace
}  // namespace coplan
