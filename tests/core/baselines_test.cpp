#include "coplan/baselines.hpp"

#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

namespace coplan::baselines {
namespace {

// Round-off bound for solves of these small, well-conditioned systems.
constexpr double kSolveTol = 1e-8;

TEST(StaticTps, ReproducesALinearFieldEverywhereAndInterpolatesTheData) {
  std::vector<Eigen::Vector2d> p;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 3.5);
  for (int i = 0; i < 24; ++i) p.emplace_back(u(rng), u(rng));
  StaticTps tps(p, 0.0);
  std::vector<double> v;
  for (const auto& r : p) v.push_back(5 + 2 * r.x() - 3 * r.y());
  tps.Fit(v);
  EXPECT_NEAR(tps.Evaluate({1.1, 2.9}), 5 + 2.2 - 8.7, kSolveTol);  // linear part is exact
  for (auto& x : v) x += 10 * std::sin(x);                          // not linear any more
  tps.Fit(v);
  for (size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(tps.Evaluate(p[i]), v[i], kSolveTol * 100);
}

TEST(SpaceTimeGp, FittedHyperparametersRaiseTheLikelihoodAndPredictHeldOutPointsBetter) {
  // A smooth plume (width 0.45 m, decaying over 200 s) read at 300 random points with 10 ppm
  // noise: the fixed GP (0.15 m, 30 s) is too rough; the marginal-likelihood fit must raise the
  // likelihood, refactor consistently (its prediction equals a fresh GP with the fitted values),
  // and predict 200 held-out points better (a factor 1.5 at least; measured 6 vs 73 ppm).
  auto field = [](double x, double y, double t) {
    return 800 * std::exp(-t / 200) * std::exp(-((x - 1.6) * (x - 1.6) + (y - 2.0) * (y - 2.0)) / (2 * 0.45 * 0.45));
  };
  GpOptions o;
  o.noise_std = 10;
  o.capacity = 300;
  o.fit_window = 300;
  o.fit_hyperparameters = o.nonnegative = true;
  SpaceTimeGp fitted(o), fixed(o);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.2, 3.3), ut(0, 150);
  std::normal_distribution<double> n(0, 10);
  std::vector<Eigen::Vector4d> data;  // x, y, t, reading
  for (int i = 0; i < 300; ++i) {
    const double x = u(rng), y = u(rng), t = ut(rng);
    data.emplace_back(x, y, t, field(x, y, t) + n(rng));
  }
  for (const auto& d : data) {
    fitted.Add(d.head<2>(), d(2), d(3));
    fixed.Add(d.head<2>(), d(2), d(3));
  }
  const double before = fitted.LogMarginalLikelihood(0, o.length_space_m, o.length_time_s, o.signal_std);
  const double after = fitted.FitHyperparameters();
  EXPECT_GT(after, before);
  EXPECT_GT(fitted.options().length_space_m, o.length_space_m);  // the plume is smoother than 0.15 m
  fitted.Solve();
  fixed.Solve();
  GpOptions again = fitted.options();
  again.fit_hyperparameters = false;
  SpaceTimeGp fresh(again);
  for (const auto& d : data) fresh.Add(d.head<2>(), d(2), d(3));
  fresh.Solve();
  double se_fit = 0, se_fixed = 0;
  for (int i = 0; i < 200; ++i) {
    const double x = u(rng), y = u(rng), t = ut(rng), z = field(x, y, t);
    const double f = fitted.Predict({x, y}, t);
    EXPECT_NEAR(f, fresh.Predict({x, y}, t), 1e-6 * 800);  // the refactor is the plain factor
    EXPECT_GE(f, 0.0);
    se_fit += (f - z) * (f - z);
    se_fixed += (fixed.Predict({x, y}, t) - z) * (fixed.Predict({x, y}, t) - z);
  }
  RecordProperty("rmse_fitted", std::to_string(std::sqrt(se_fit / 200)));
  RecordProperty("rmse_fixed", std::to_string(std::sqrt(se_fixed / 200)));
  EXPECT_LT(1.5 * std::sqrt(se_fit / 200), std::sqrt(se_fixed / 200));
}

TEST(SpaceTimeGp, IncrementalCholeskyMatchesADenseSolve) {
  GpOptions o;
  o.length_space_m = 0.4;
  o.length_time_s = 30;
  o.signal_std = 100;
  o.noise_std = 5;
  o.capacity = 60;
  SpaceTimeGp gp(o);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 2);
  std::vector<Eigen::Vector3d> x;
  Eigen::VectorXd y(60);
  for (int i = 0; i < 60; ++i) {
    x.emplace_back(u(rng), u(rng), i * 0.5);
    y(i) = 50 * std::sin(x[i].x()) + 20 * x[i].y();
    ASSERT_TRUE(gp.Add(x[i].head<2>(), x[i].z(), y(i)));
  }
  EXPECT_FALSE(gp.Add({0, 0}, 0, 1)) << "capacity reached";
  gp.Solve();
  auto k = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return o.signal_std * o.signal_std *
           std::exp(-0.5 * ((a.head<2>() - b.head<2>()).squaredNorm() / (o.length_space_m * o.length_space_m) +
                            (a.z() - b.z()) * (a.z() - b.z()) / (o.length_time_s * o.length_time_s)));
  };
  Eigen::MatrixXd K(60, 60);
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) K(i, j) = k(x[i], x[j]) + (i == j ? o.noise_std * o.noise_std : 0);
  const Eigen::VectorXd alpha = K.llt().solve(y);
  const Eigen::Vector3d q(1.0, 0.7, 20.0);
  double want = 0;
  for (int i = 0; i < 60; ++i) want += k(x[i], q) * alpha(i);
  EXPECT_NEAR(gp.Predict(q.head<2>(), q.z()), want, kSolveTol * std::abs(want) + kSolveTol);
}

TEST(GridKalmanFilter, OneReadingAtANodeGivesTheScalarPosterior) {
  GridKfOptions o;
  o.grid = GridGeometry::Spanning(2.0, 2.0, 11, 11);
  o.noise_std = 30;
  o.prior_std = 400;
  GridKalmanFilter kf(o);
  const Eigen::Vector2d node(o.grid.x(5), o.grid.y(5));
  kf.Step({node}, {1000.0});
  std::vector<double> m;
  kf.Map(&m);
  const double s0 = o.prior_std * o.prior_std * (1 + 1e-6), sn = o.noise_std * o.noise_std;
  EXPECT_NEAR(m[5 * 11 + 5], 1000.0 * s0 / (s0 + sn), kSolveTol * 1000);
  EXPECT_EQ(m[0], o.ambient) << "boundary is Dirichlet";
}

// The transition is the explicit scheme of the true PDE: the lowest sine mode is an exact
// eigenvector of it, so with no readings it decays by the scheme's factor per sub-step.
TEST(GridKalmanFilter, PredictionDecaysTheLowestModeByTheSchemesFactor) {
  GridKfOptions o;
  o.grid = GridGeometry::Spanning(1.0, 1.0, 21, 21);
  o.diffusivity = 0.01;
  o.noise_std = 1e-3;  // the first step pins the state to the readings
  o.prior_std = 10;
  o.process_std = 0;
  GridKalmanFilter kf(o);
  std::vector<Eigen::Vector2d> p;
  std::vector<double> v;
  for (int j = 1; j < 20; ++j)
    for (int i = 1; i < 20; ++i) {
      p.emplace_back(o.grid.x(i), o.grid.y(j));
      v.push_back(std::sin(M_PI * p.back().x()) * std::sin(M_PI * p.back().y()));
    }
  kf.Step(p, v);
  const int steps = 20;
  for (int k = 0; k < steps; ++k) kf.Step({}, {});
  std::vector<double> m;
  kf.Map(&m);
  const double h = o.grid.dx, dt = o.ts_s / kf.substeps();
  const double eig = 2 * 4 / (h * h) * std::pow(std::sin(M_PI * h / 2), 2);  // of -lap_h on this mode
  const double want = std::pow(1 - dt * o.diffusivity * eig, steps * kf.substeps());
  constexpr double kPinning = 1e-6;  // readings with 1e-3 noise against a prior std of 10
  EXPECT_NEAR(m[10 * 21 + 10] / want, 1.0, kPinning);
  // And that factor is the PDE's decay within the scheme's O(h^2 + dt) error: space ~0.8 %, explicit
  // Euler ~(dt eig D)^2 / 2 per sub-step ~1 %; measured 1.35 %.
  EXPECT_NEAR(want / std::exp(-2 * M_PI * M_PI * o.diffusivity * steps * o.ts_s), 1.0, 0.02);
}

TEST(ResampleBilinear, IsExactForALinearField) {
  const GridGeometry a = GridGeometry::Spanning(3.5, 3.5, 21, 21), b = GridGeometry::Spanning(3.5, 3.5, 71, 71);
  std::vector<double> v(static_cast<size_t>(a.size())), out;
  for (int j = 0; j < a.ny; ++j)
    for (int i = 0; i < a.nx; ++i) v[static_cast<size_t>(j) * a.nx + i] = 3 * a.x(i) - a.y(j);
  ResampleBilinear(a, v, b, &out);
  for (int j = 0; j < b.ny; ++j)
    for (int i = 0; i < b.nx; ++i) EXPECT_NEAR(out[static_cast<size_t>(j) * b.nx + i], 3 * b.x(i) - b.y(j), 1e-12);
}

}  // namespace
}  // namespace coplan::baselines
