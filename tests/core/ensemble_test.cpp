// Ensemble estimator (mapper/core/ensemble.hpp): the analysis against the exact Kalman update,
// the forecast against the walled box's sine-series solution, determinism, failure modes.
#include "coplan/ensemble.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "coplan/grid.hpp"
#include "coplan/spline.hpp"

namespace coplan {
namespace {

constexpr double kPi = 3.14159265358979323846;

EnsembleOptions Small(int members, int nodes = 8) {
  EnsembleOptions o;
  o.grid = GridGeometry::Spanning(3.5, 3.5, nodes, nodes);
  o.members = members;
  o.seed = 7;
  o.localisation_m = 1e6;  // no localisation: the analysis is the plain EnKF
  o.rtps_field = 0.0;
  o.rtps_theta = 0.0;
  o.gate_sigma = 0.0;
  o.blobs_max = 1;
  return o;
}

TEST(Ensemble, GaspariCohnIsOneAtZeroZeroAtSupportAndDecreasing) {
  EXPECT_DOUBLE_EQ(GaspariCohn(0.0, 0.6), 1.0);
  EXPECT_DOUBLE_EQ(GaspariCohn(0.6, 0.6), 0.0);
  EXPECT_DOUBLE_EQ(GaspariCohn(0.9, 0.6), 0.0);
  double prev = 1.0;
  for (double r = 0.01; r < 0.6; r += 0.01) {
    const double g = GaspariCohn(r, 0.6);
    EXPECT_LE(g, prev + 1e-15);
    EXPECT_GE(g, 0.0);
    prev = g;
  }
  // Continuous at the half-width, where the two branches meet (tolerance: round-off).
  EXPECT_NEAR(GaspariCohn(0.3 - 1e-9, 0.6), GaspariCohn(0.3 + 1e-9, 0.6), 1e-8);
}

// Linear-Gaussian toy: members drawn from N(m, P) over an 8 x 8 grid plus theta (log D); one
// reading at a node (bilinear H picks that node). The ensemble's posterior mean and covariance
// of the observed node, a neighbour and theta must equal the exact Kalman update within the
// Monte-Carlo error of N = 20000 members.
TEST(Ensemble, AnalysisEqualsTheExactKalmanUpdateOnALinearGaussianToy) {
  const int n = 20000;
  EnsembleOptions o = Small(n);
  EnsembleEstimator en(o);
  const GridGeometry& g = o.grid;
  const int nc = g.size(), dim = nc + 1;
  // Prior: mean 100 in the field, log D -5.5; covariance: squared-exponential over nodes
  // (sd 30, length 1 m), theta correlated 0.6 with the observed node.
  const int obs = 3 * g.nx + 4;
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(dim, dim);
  for (int a = 0; a < nc; ++a)
    for (int b = 0; b < nc; ++b) {
      const double dx = g.x(a % g.nx) - g.x(b % g.nx), dy = g.y(a / g.nx) - g.y(b / g.nx);
      P(a, b) = 900.0 * std::exp(-(dx * dx + dy * dy) / 2.0);
    }
  for (int a = 0; a < nc; ++a) P(a, nc) = P(nc, a) = 0.6 * 30.0 * 0.5 * P(a, obs) / 900.0;
  P(nc, nc) = 0.25;
  Eigen::VectorXd m = Eigen::VectorXd::Constant(dim, 100.0);
  m(nc) = -5.5;
  const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(P + 1e-3 * Eigen::MatrixXd::Identity(dim, dim)).matrixL();
  GaussianStream rng(99);
  EnsembleEstimator::StateMatrix x(dim, n);
  Eigen::VectorXd w(dim);
  for (int k = 0; k < n; ++k) {
    for (int d = 0; d < dim; ++d) w(d) = rng.Next();
    x.col(k) = m + L * w;
  }
  ASSERT_TRUE(en.SetState(x));
  const double R = 20.0 * 20.0, y = 160.0;
  // (a) With the ensemble's own prior moments the square-root update is exact: mean and
  //     covariance equal the Kalman update up to round-off (relative 1e-9).
  const Eigen::VectorXd mean0 = x.rowwise().mean();
  const Eigen::MatrixXd A = x.colwise() - mean0;
  const Eigen::MatrixXd P0 = A * A.transpose() / (n - 1);
  const Eigen::VectorXd K = P0.col(obs) / (P0(obs, obs) + R);
  const Eigen::VectorXd mean1 = mean0 + K * (y - mean0(obs));
  const Eigen::MatrixXd P1 = P0 - K * P0.row(obs);
  // (b) Against the exact update of the true prior N(m, P): equal within the Monte-Carlo error
  //     of N members (5 standard errors: the mean's sqrt(P/N) scaled by the innovation's size
  //     over its sd for the gain's own error; the covariance's relative sqrt(2/N)).
  const Eigen::VectorXd Kt = P.col(obs) / (P(obs, obs) + R);
  const Eigen::VectorXd mt = m + Kt * (y - m(obs));
  const Eigen::MatrixXd Pt = P - Kt * P.row(obs);
  en.Analyse({{g.x(obs % g.nx), g.y(obs / g.nx), y, 20.0}});
  const auto& xa = en.state();
  const Eigen::VectorXd ma = xa.rowwise().mean();
  const Eigen::MatrixXd Aa = xa.colwise() - ma;
  const Eigen::MatrixXd Pa = Aa * Aa.transpose() / (n - 1);
  const double z = std::abs(y - m(obs)) / std::sqrt(P(obs, obs) + R);
  for (int row : {obs, obs + 1, obs + g.nx, g.nx + 1, nc}) {
    EXPECT_NEAR(ma(row), mean1(row), 1e-9 * (std::abs(mean1(row)) + 1)) << "row " << row;
    EXPECT_NEAR(Pa(row, row), P1(row, row), 1e-9 * P0(row, row)) << "row " << row;
    EXPECT_NEAR(ma(row), mt(row), 5.0 * std::sqrt(P(row, row) / n) * (1 + z)) << "row " << row;
    EXPECT_NEAR(Pa(row, row), Pt(row, row), 5.0 * std::sqrt(2.0 / n) * P(row, row)) << "row " << row;
  }
  EXPECT_TRUE((xa.row(0).array() == x.row(0).array()).all()) << "a wall node (Dirichlet) was updated";
  EXPECT_NEAR(Pa(obs, nc), P1(obs, nc), 1e-9 * std::sqrt(P0(obs, obs) * P0(nc, nc)));
  EXPECT_NEAR(Pa(obs, nc), Pt(obs, nc), 5.0 * std::sqrt(2.0 / n) * std::sqrt(P(obs, obs) * P(nc, nc)));
  // The update moved theta toward the reading through its correlation (positive here).
  EXPECT_GT(ma(nc), mean0(nc));
  EXPECT_EQ(en.status().assimilated, 1);
}

// Walled box [0,L]^2 with z = 0 on the walls: z0 = A sin(pi x/L) sin(2 pi y/L) decays as
// exp(-D pi^2 (1 + 4)/L^2 t). Every member carries the same D; after 60 s the forecast must
// match the sine series to the central-difference error O((pi dx / L)^2) of the mode's
// eigenvalue (tolerance 0.5 % of A on a 36 x 36 grid; the measured error is about 0.1 %).
TEST(Ensemble, ForecastMatchesTheSineSeriesSolutionOfTheWalledBox) {
  EnsembleOptions o = Small(4, 36);
  o.ts_s = 1.0;
  EnsembleEstimator en(o);
  const GridGeometry& g = o.grid;
  const double L = 3.5, A = 1000.0, D = 0.006;
  EnsembleEstimator::StateMatrix x(g.size() + 1, 4);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      x.row(j * g.nx + i).setConstant(A * std::sin(kPi * g.x(i) / L) * std::sin(2 * kPi * g.y(j) / L));
  x.row(g.size()).setConstant(std::log(D));
  ASSERT_TRUE(en.SetState(x));
  const int steps = 60;
  for (int k = 0; k < steps; ++k) en.Forecast();
  const double decay = std::exp(-D * kPi * kPi * 5.0 / (L * L) * steps);
  double worst = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double exact = A * decay * std::sin(kPi * g.x(i) / L) * std::sin(2 * kPi * g.y(j) / L);
      worst = std::max(worst, std::abs(en.state()(j * g.nx + i, 0) - exact));
    }
  EXPECT_LT(worst, 0.005 * A) << "decay factor " << decay;
  EXPECT_GT(decay, 0.1);  // the test sees real decay, not a field that stayed put
  EXPECT_NEAR(en.theta()(0), D, 1e-15);
}

std::vector<EnsembleEstimator::Reading> Readings(int k) {
  std::vector<EnsembleEstimator::Reading> r;
  for (int i = 0; i < 4; ++i) r.push_back({1.0 + 0.3 * i, 1.5 + 0.01 * k, 500.0 * std::exp(-0.01 * k) + 3.0 * i, 20.0});
  return r;
}

TEST(Ensemble, TheSameSeedGivesTheSameBits) {
  EnsembleOptions o = Small(30, 20);
  o.localisation_m = 0.6;
  o.rtps_field = 0.5;
  EnsembleEstimator a(o), b(o);
  for (int k = 0; k < 20; ++k) {
    a.Analyse(Readings(k));
    a.Forecast();
    b.Analyse(Readings(k));
    b.Forecast();
  }
  ASSERT_EQ(a.state().size(), b.state().size());
  EXPECT_EQ(0, std::memcmp(a.state().data(), b.state().data(), sizeof(double) * a.state().size()));
  o.seed = 8;
  EnsembleEstimator c(o);
  c.Analyse(Readings(0));
  EXPECT_NE(0, std::memcmp(a.state().data(), c.state().data(), sizeof(double) * a.state().size()));
}

// A diverging ensemble: readings far from anything the members hold (10^5 ppm where they say
// ~0) with the gate off. The running NIS must cross the threshold and be counted once per
// episode; the field anomalies are inflated in response.
TEST(Ensemble, DivergenceIsDetectedCountedAndAnswered) {
  EnsembleOptions o = Small(40, 12);
  o.blobs_max = 0;  // every member ambient: no spread where the readings are
  o.nis_window = 20;
  EnsembleEstimator en(o);
  for (int k = 0; k < 30; ++k) en.Analyse({{1.7, 1.7, 1e5, 20.0}});
  EXPECT_GE(en.status().divergence_events, 1);
  EXPECT_GT(en.status().nis_mean, o.divergence_nis);
  EXPECT_GE(en.status().collapsed_steps, 1);  // no spread at all where the reading is: collapse
}

// A filter started confidently wrong (every member's plume at one place, its spread a hundredth
// of the prior's) on readings of a plume elsewhere: with the gate trusted, it refuses them as
// outliers and stays wrong; with the gate distrusted after a run of refusals (the default), it
// admits them, widens its spread and follows them. It says so in both cases while inconsistent.
struct ConfidentlyWrong {
  double refused_share = 0, error_at_truth = 0;
  long long distrust_events = 0;
  std::string problem;
};

ConfidentlyWrong RunConfidentlyWrong(double distrust_share) {
  EnsembleOptions o = Small(60, 16);
  o.localisation_m = 4.0;
  o.rtps_field = 0.5;
  o.gate_sigma = 5.0;
  o.nis_window = 40;
  o.gate_distrust_share = distrust_share;
  EnsembleEstimator en(o);
  const GridGeometry& g = o.grid;
  EnsembleEstimator::StateMatrix x = en.state();
  const int nc = g.size();
  for (int m = 0; m < o.members; ++m)
    for (int c = 0; c < nc; ++c) {  // a plume of 3000 at (0.8, 0.8), members a hundredth apart
      const double dx = g.x(c % g.nx) - 0.8, dy = g.y(c / g.nx) - 0.8;
      x(c, m) = 3000 * std::exp(-(dx * dx + dy * dy) / (2 * 0.3 * 0.3)) * (1 + 1e-2 * (m - o.members / 2) / o.members);
    }
  EXPECT_TRUE(en.SetState(x));
  // The truth: a plume of 3000 at (2.6, 2.6), read by 9 sensors about it, noise 10.
  const auto truth = [](double px, double py) {
    const double dx = px - 2.6, dy = py - 2.6;
    return 3000 * std::exp(-(dx * dx + dy * dy) / (2 * 0.3 * 0.3));
  };
  GaussianStream noise(5);
  for (int k = 0; k < 60; ++k) {
    std::vector<EnsembleEstimator::Reading> rs;
    for (double sx : {2.3, 2.6, 2.9})
      for (double sy : {2.3, 2.6, 2.9}) rs.push_back({sx, sy, truth(sx, sy) + 10 * noise.Next(), 10.0});
    en.Analyse(rs);
  }
  ConfidentlyWrong out;
  const auto& st = en.status();
  out.refused_share = static_cast<double>(st.rejected_gate) / static_cast<double>(st.judged);
  out.error_at_truth = std::abs(en.Probe(2.6, 2.6).z - truth(2.6, 2.6));
  out.distrust_events = st.distrust_events;
  out.problem = en.ConsistencyProblem();
  return out;
}

TEST(Ensemble, AGateNeverLocksInAConfidentlyWrongState) {
  const ConfidentlyWrong trusted = RunConfidentlyWrong(0.0), distrusted = RunConfidentlyWrong(0.2);
  std::printf("gate trusted: %.0f %% refused, error at the plume %.0f; distrusted: %.0f %% refused, error %.0f\n",
              100 * trusted.refused_share, trusted.error_at_truth, 100 * distrusted.refused_share,
              distrusted.error_at_truth);
  // Trusted, the gate refuses nearly every reading and the map stays at the wrong plume.
  EXPECT_GT(trusted.refused_share, 0.9);
  EXPECT_GT(trusted.error_at_truth, 2000);
  EXPECT_NE(trusted.problem.find("gate refused"), std::string::npos) << trusted.problem;
  // Distrusted after the first window of refusals: admitted, followed (the plume's peak within a
  // tenth of its height), and the refusals stop.
  EXPECT_GE(distrusted.distrust_events, 1);
  EXPECT_LT(distrusted.refused_share, 0.5);
  EXPECT_LT(distrusted.error_at_truth, 300);
}

TEST(Ensemble, ACollapsedThetaSpreadIsHeldAtItsFloor) {
  EnsembleOptions o = Small(40, 12);
  o.d_log_floor = 0.05;
  EnsembleEstimator en(o);
  EnsembleEstimator::StateMatrix x = en.state();
  for (int m = 0; m < o.members; ++m) x(o.grid.size(), m) = std::log(0.004) + 1e-9 * m;  // collapsed
  ASSERT_TRUE(en.SetState(x));
  en.Analyse(Readings(0));
  const auto u = en.state().row(o.grid.size());
  const double sd = std::sqrt((u.array() - u.mean()).square().sum() / (o.members - 1));
  EXPECT_NEAR(sd, 0.05, 1e-9);
}

TEST(Ensemble, NonFiniteMembersAreReplacedAndCounted) {
  EnsembleOptions o = Small(20, 10);
  EnsembleEstimator en(o);
  EnsembleEstimator::StateMatrix x = en.state();
  x(5, 3) = NAN;
  x(o.grid.size(), 7) = INFINITY;
  ASSERT_TRUE(en.SetState(x));
  en.Forecast();
  EXPECT_EQ(en.status().reset_members, 2);
  EXPECT_TRUE(en.state().allFinite());
}

TEST(Ensemble, BadReadingsAreRefusedAndCountedNotAssimilated) {
  EnsembleOptions o = Small(20, 10);
  o.gate_sigma = 5.0;
  EnsembleEstimator en(o);
  const EnsembleEstimator::StateMatrix before = en.state();
  en.Analyse(
      {{NAN, 1, 1, 20}, {1, 1, INFINITY, 20}, {1, 1, 1, 0}, {-1, 1, 1, 20}, {1, 9, 1, 20}, {1.75, 1.75, 1e9, 20}});
  EXPECT_EQ(en.status().rejected_nonfinite, 3);
  EXPECT_EQ(en.status().rejected_outside, 2);
  EXPECT_EQ(en.status().rejected_gate, 1);
  EXPECT_EQ(en.status().assimilated, 0);
  EXPECT_TRUE((en.state().array() == before.array()).all());
}

TEST(Ensemble, OutputOfAnExcessFieldIsNeverBelowAmbientButMembersAreNotClipped) {
  EnsembleOptions o = Small(20, 10);
  o.ambient = 400.0;
  EnsembleEstimator en(o);
  EnsembleEstimator::StateMatrix x = en.state();
  x.topRows(o.grid.size()).setConstant(350.0);  // below ambient everywhere
  ASSERT_TRUE(en.SetState(x));
  std::vector<double> mean, sd;
  en.MapOn(GridGeometry::Spanning(3.5, 3.5, 15, 15), &mean, &sd);
  for (double v : mean) EXPECT_GE(v, 400.0);
  EXPECT_DOUBLE_EQ(en.state()(11, 0), 350.0);
}

// A continuous release (a leak) at an unknown place, on for the first 60 s of a 120 s record, in
// a walled box with D = 0.004: the truth is the box's finite-difference solution with the source
// inside every sub-step (the estimator adds it once per step: not the same discretisation), read
// by 9 fixed sensors with noise. With release rows the ensemble finds the release and its rate and
// maps the plume; without them (its prior of blobs anywhere) it cannot create the mass.
struct LeakRun {
  double map_rmse = 0;  // over the grid at the end, units
  EnsembleEstimator::Release release;
  double rate_mid = 0;  // the rate estimate at 50 s, while the release is on
};

constexpr double kLeakX = 1.3, kLeakY = 2.1, kLeakRate = 200.0, kLeakSigma = 0.2;  // m, units/s, m

LeakRun RunLeak(bool release_rows) {
  EnsembleOptions o = Small(80, 24);
  // The members' own release rows are the subject: the identifier beside them is off (a release
  // that stops after 60 s is neither of its shapes; ReleaseIdentifier has its own tests).
  o.identifier.enabled = false;
  o.localisation_m = 4.0;
  o.rtps_field = 0.5;
  o.rtps_theta = 0.1;
  if (release_rows) {
    o.blobs_max = 0;
    o.release_rate_std = 300.0;
    o.release_rate_walk = 10.0;
    o.release_sigma_m = kLeakSigma;
  } else {
    o.blobs_max = 2;
  }
  EnsembleEstimator en(o);
  const GridGeometry& g = o.grid;
  ModelOperator op;
  op.terms = {Term::kLap};
  op.theta = {0.004};
  std::vector<double> z(static_cast<size_t>(g.size()), 0.0), scratch, source(z.size(), 0.0);
  for (int j = 1; j < g.ny - 1; ++j)
    for (int i = 1; i < g.nx - 1; ++i) {
      const double dx = g.x(i) - kLeakX, dy = g.y(j) - kLeakY;
      source[static_cast<size_t>(j * g.nx + i)] =
          kLeakRate * std::exp(-(dx * dx + dy * dy) / (2 * kLeakSigma * kLeakSigma));
    }
  const std::vector<double> none(z.size(), 0.0);
  GaussianStream noise(3);
  LeakRun out;
  for (int k = 0; k < 120; ++k) {
    std::vector<EnsembleEstimator::Reading> rs;
    for (double sx : {0.9, 1.75, 2.6})
      for (double sy : {0.9, 1.75, 2.6})
        rs.push_back({sx, sy, CatmullRomProbe(g, z, sx, sy).z + 10.0 * noise.Next(), 10.0});
    en.Analyse(rs);
    en.Forecast();
    if (k == 50) out.rate_mid = en.release().rate;
    const int n = 20;  // 0.05 s sub-steps: far inside the stability limit at D = 0.004
    ExplicitSteps(g, op, 1.0 / n, n, k < 60 ? &source : &none, &z, &scratch);
  }
  std::vector<double> mean;
  en.MapOn(g, &mean, nullptr);
  double se = 0;
  for (size_t c = 0; c < z.size(); ++c) se += (mean[c] - z[c]) * (mean[c] - z[c]);
  out.map_rmse = std::sqrt(se / static_cast<double>(z.size()));
  out.release = en.release();
  return out;
}

TEST(Ensemble, AContinuousReleaseIsFoundAndMapped) {
  const LeakRun with = RunLeak(true), without = RunLeak(false);
  std::printf(
      "[ figures  ] release at (%.3f, %.3f) m +- (%.3f, %.3f), rate at 50 s %.1f, at the end %.1f; map RMSE %.2f "
      "(without release rows %.2f)\n",
      with.release.x_m, with.release.y_m, with.release.x_std, with.release.y_std, with.rate_mid, with.release.rate,
      with.map_rmse, without.map_rmse);
  // Where: within 0.1 m, half the release's sigma (the sensors are 0.85 m apart; measured 3 mm).
  EXPECT_LT(std::hypot(with.release.x_m - kLeakX, with.release.y_m - kLeakY), 0.1)
      << with.release.x_m << ", " << with.release.y_m;
  // How much, while it is on: within 20 % (the rate is a random walk of 10 units/s per sqrt(s)
  // and the sensors see the release only through the plume's spread; measured 0.4 %).
  EXPECT_NEAR(with.rate_mid, kLeakRate, 0.2 * kLeakRate);
  // Off by the end: the random walk lets the rate fall once the readings stop rising.
  EXPECT_LT(with.release.rate, 0.2 * kLeakRate);
  // The map: a tenth of the error without release rows (measured 1.3 against 179 units).
  EXPECT_LT(with.map_rmse, 0.1 * without.map_rmse) << with.map_rmse << " vs " << without.map_rmse;
  EnsembleEstimator plain(Small(20));
  EXPECT_FALSE(plain.has_release());
  EXPECT_EQ(plain.state().rows(), Small(20).grid.size() + 1);  // no release rows unless asked for
}

// v's random walk: without readings, each v row's spread grows as sqrt(prior^2 + k w^2 ts).
TEST(Ensemble, AVelocityWalkWidensTheSpreadAsItShould) {
  EnsembleOptions o = Small(2000, 8);
  o.terms = {Term::kLap, Term::kZx, Term::kZy};
  o.v_walk_m_s = 0.002;
  EnsembleEstimator en(o);
  const int nc = o.grid.size();
  for (int k = 0; k < 25; ++k) en.Forecast();
  for (int t = 1; t <= 2; ++t) {
    const auto u = en.state().row(nc + t);
    const double sd = std::sqrt((u.array() - u.mean()).square().sum() / (o.members - 1));
    const double want = std::sqrt(o.v_std_m_s * o.v_std_m_s + 25 * o.v_walk_m_s * o.v_walk_m_s);
    EXPECT_NEAR(sd, want, 4 * want / std::sqrt(2.0 * o.members)) << "term " << t;  // 4 sampling sds of a sd
  }
}

// The field's model error: after one forecast of a flat excess E (D at its floor, so the PDE
// leaves the interior as it was), each member's log(z / E) at a node has mean -s^2/2 and sd s
// (s = field_error_rel sqrt(ts)), and two nodes r apart are correlated exp(-r^2 / (2 l^2)).
TEST(Ensemble, FieldModelErrorIsLogNormalWithItsStatedSpreadAndCorrelation) {
  EnsembleOptions o = Small(4000, 16);
  o.blobs_max = 0;
  o.d_median_m2_s = o.min_diffusivity;
  o.d_log_std = 1e-6;
  o.field_error_rel = 0.1;
  o.field_error_length_m = 0.5;
  EnsembleEstimator en(o);
  const int nc = o.grid.size(), n = o.members;
  constexpr double kExcess = 1000.0;
  EnsembleEstimator::StateMatrix x = en.state();
  x.topRows(nc).setConstant(kExcess);
  ASSERT_TRUE(en.SetState(x));
  en.Forecast();
  const int nx = o.grid.nx, c = 7 * nx + 7;  // a node 1.6 m from every wall
  auto logs = [&](int node) { return (en.state().row(node).array() / kExcess).log().matrix().eval(); };
  const Eigen::RowVectorXd a = logs(c), b = logs(c + 2);  // b is 2 dx east of a
  const double ma = a.mean(), sa = std::sqrt((a.array() - ma).square().sum() / (n - 1));
  const double mb = b.mean(), sb = std::sqrt((b.array() - mb).square().sum() / (n - 1));
  const double rho = ((a.array() - ma) * (b.array() - mb)).sum() / ((n - 1) * sa * sb);
  const double s = o.field_error_rel, r = 2 * o.grid.dx, want_rho = std::exp(-r * r / (2 * 0.25));
  // 5 sampling sds of each statistic at N = 4000 (a mean: s / sqrt(N); a sd: s / sqrt(2N); a
  // correlation: (1 - rho^2) / sqrt(N)); the PDE's own change at D = 1e-5 is below 1e-6 here.
  EXPECT_NEAR(ma, -0.5 * s * s, 5 * s / std::sqrt(n));
  EXPECT_NEAR(sa, s, 5 * s / std::sqrt(2.0 * n));
  EXPECT_NEAR(rho, want_rho, 5 * (1 - want_rho * want_rho) / std::sqrt(n)) << "r " << r;
  // Off: the same forecast leaves the flat excess where it was.
  o.field_error_rel = 0;
  EnsembleEstimator off(o);
  ASSERT_TRUE(off.SetState(x));
  off.Forecast();
  EXPECT_NEAR(off.state()(c, 0), kExcess, 1e-3);
}

TEST(Ensemble, OptionsRefuseUnsupportedTermsAndNonsense) {
  EnsembleOptions o = Small(20);
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.terms = {Term::kLap, Term::kZLap};
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("z*lap"), std::string::npos) << why;
  o = Small(20);
  o.terms = {Term::kLap, Term::kLap};
  EXPECT_FALSE(o.IsValid(&why));
  o = Small(20);
  o.d_log_std = NAN;
  EXPECT_FALSE(o.IsValid(&why));
  o = Small(2);
  EXPECT_FALSE(o.IsValid(&why));
  o = Small(20);
  o.release_rate_std = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("release_rate_std"), std::string::npos) << why;
  o = Small(20);
  o.release_sigma_m = 0;
  EXPECT_FALSE(o.IsValid(&why));
  o = Small(20);
  o.v_walk_m_s = NAN;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("v_walk_m_s"), std::string::npos) << why;
  for (double bad : {-0.1, 1.5, static_cast<double>(NAN)}) {
    o = Small(20);
    o.field_error_rel = bad;
    EXPECT_FALSE(o.IsValid(&why)) << bad;
    EXPECT_NE(why.find("field_error_rel"), std::string::npos) << why;
  }
  o = Small(20);
  o.field_error_length_m = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("field_error_length_m"), std::string::npos) << why;
  o = Small(20);
  o.field_error_modes = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("field_error_modes"), std::string::npos) << why;
  o = Small(20);
  o.gate_sigma = 5;
  o.huber_sigma = 5;  // nothing would ever be down-weighted: refused before
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("huber_sigma"), std::string::npos) << why;
  o.huber_sigma = -1;
  EXPECT_FALSE(o.IsValid(&why));
}

TEST(Ensemble, AReleaseCentreOutsideTheRoomIsReflectedBackIntoIt) {
  constexpr double kTol = 1e-12;
  EXPECT_NEAR(ReflectInto(1.0, 0.5, 3.0), 1.0, kTol);     // inside: unchanged
  EXPECT_NEAR(ReflectInto(0.2, 0.5, 3.0), 0.8, kTol);     // 0.3 beyond the low wall
  EXPECT_NEAR(ReflectInto(3.4, 0.5, 3.0), 2.6, kTol);     // 0.4 beyond the high one
  EXPECT_NEAR(ReflectInto(-6.25, 0.5, 3.0), 2.25, kTol);  // far out: 7.25, -1.25, then 2.25
  EXPECT_NEAR(ReflectInto(5.5, 0.5, 3.0), 0.5, kTol);     // exactly two widths on: the low wall
  EXPECT_TRUE(std::isnan(ReflectInto(NAN, 0.5, 3.0)));
  EXPECT_EQ(ReflectInto(7.0, 1.5, 1.5), 1.5);  // no width: the one place there is
  for (double v = -20; v <= 20; v += 0.37) {
    const double r = ReflectInto(v, 0.5, 3.0);
    EXPECT_GE(r, 0.5);
    EXPECT_LE(r, 3.0);
  }
}

// Bounded influence: a reading within huber_sigma is the plain update; one beyond it is given the
// noise that puts its normalised innovation at huber_sigma, so the analysis moves the predicted
// reading by s2 h^2 / d (s2 its predicted variance, d the innovation): at most h predicted sds,
// less the farther out it is. The reading sits on a node and nothing is localised, so the node's
// row is the predicted reading and its mean moves by exactly K d.
TEST(Ensemble, AReadingBeyondTheHuberBoundPullsWithBoundedInfluence) {
  EnsembleOptions o = Small(40, 10);
  o.huber_sigma = 3;
  const int node = 4 * 10 + 4;
  const double x = o.grid.x(4), y = o.grid.y(4), noise = 20;
  auto shift = [&](double value, double* s2, long long* downweighted) {
    EnsembleEstimator en(o);
    const auto row = en.state().row(node);
    const double before = row.mean();
    *s2 = (row.array() - before).square().sum() / (o.members - 1);
    en.Analyse({{x, y, value, noise}});
    *downweighted = en.status().downweighted;
    EXPECT_EQ(en.status().assimilated, 1);
    return std::make_pair(en.state().row(node).mean() - before, before);
  };
  double s2 = 0;
  long long down = 0;
  constexpr double kRel = 1e-9;  // round-off of one serial update
  // Within the bound (1 predicted sd beyond the mean): the plain Kalman shift.
  {
    EnsembleEstimator probe(o);
    const double mean = probe.state().row(node).mean();
    const double sd0 =
        std::sqrt((probe.state().row(node).array() - mean).square().sum() / (o.members - 1) + noise * noise);
    const auto [dz, m] = shift(mean + sd0, &s2, &down);
    EXPECT_EQ(down, 0);
    EXPECT_NEAR(dz, s2 / (s2 + noise * noise) * sd0, kRel * sd0);
    // Far beyond (100 and 1e6 total sds): s2 h^2 / d, below h predicted sds and shrinking.
    for (double k : {100.0, 1e6}) {
      const double d = k * sd0;
      const auto [dzk, mk] = shift(m + d, &s2, &down);
      EXPECT_EQ(down, 1);
      EXPECT_NEAR(dzk, s2 * 9 / d, kRel * std::abs(dzk) + 1e-12);
      EXPECT_LE(dzk, 3 * std::sqrt(s2));
      EXPECT_GT(dzk, 0);
    }
  }
}

}  // namespace
}  // namespace coplan
