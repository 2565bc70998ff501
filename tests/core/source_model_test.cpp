// Parametric release estimator (mapper/core/source_model.hpp): its solution against the free-space
// puff and the simulated walled truth, its fit of noise-free and noisy readings, the fit check,
// bad input, determinism.
#include "coplan/source_model.hpp"

#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "coplan/exact_field.hpp"
#include "coplan/field_source.hpp"

namespace coplan {
namespace {

constexpr double kPi = 3.14159265358979323846;

SourceOptions Options(std::vector<Term> terms) {
  SourceOptions o;
  o.domain = GridGeometry::Spanning(3.5, 3.5, 4, 4);
  o.terms = std::move(terms);
  return o;
}

const std::vector<Term> kAdvection = {Term::kLap, Term::kZx, Term::kZy};

// The theta of a drift v: theta(z_x) = -v_x.
ThetaVec Theta(double d, double vx, double vy) {
  ThetaVec t(3);
  t << d, -vx, -vy;
  return t;
}

// A formation of 4 agents 0.3 m about a centre circling the domain's middle (radius 0.9 m),
// read at every step: the stored readings of `steps` steps of the field f.
template <class F>
void Feed(SourceEstimator* e, int steps, double noise, uint64_t seed, F f) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < steps; ++k) {
    const double t = k * 1.0, a = 2 * kPi * k / 400.0;
    const double cx = 1.75 + 0.9 * std::cos(a), cy = 1.75 + 0.9 * std::sin(a);
    std::vector<RawReading> r;
    for (int i = 0; i < 4; ++i) {
      const double x = cx + 0.3 * std::cos(kPi / 2 * i), y = cy + 0.3 * std::sin(kPi / 2 * i);
      r.push_back({x, y, f(x, y, t) + noise * n(rng), noise > 1 ? noise : 1.0});
    }
    e->Analyse(r);
    e->Forecast();
  }
}

TEST(Source, ExcessEqualsTheFreeSpacePuffWhileTheWallsAreFarAway) {
  // Release 1.75 m from every wall, sigma 0.25 m: at t = 10 s (sigma(t) 0.38 m) the walls' image
  // terms are below exp(-1.75^2 / (2 * 0.38^2)) = 2.5e-5 of the peak; the modes and quadrature
  // error is far below that. Tolerance: 1e-4 of the peak.
  SourceEstimator e(Options(kAdvection));
  PuffOptions p;
  p.amplitude = 5000;
  p.x0_m = 1.75;
  p.y0_m = 1.75;
  p.sigma_m = 0.25;
  p.diffusivity_m2_s = 0.004;
  p.vx_m_s = 0.003;
  p.vy_m_s = -0.002;
  AnalyticPuff puff(p);
  const Eigen::VectorXd u =
      e.ToParameters(Eigen::Vector4d(p.amplitude, p.x0_m, p.y0_m, p.sigma_m), Theta(0.004, 0.003, -0.002));
  double worst = 0;
  for (double x = 1.0; x <= 2.5; x += 0.1)
    for (double y = 1.0; y <= 2.5; y += 0.1)
      worst = std::max(worst, std::abs(e.Excess(u, x, y, 10.0) - puff.Sample(x, y, 10.0).z));
  EXPECT_LT(worst, 1e-4 * p.amplitude);
}

TEST(Source, ExcessMatchesTheSimulatedWalledTruthOnceThePlumeReachesTheWalls) {
  // The simulated truth (explicit central differences, 141 x 141 nodes, walls at ambient) against
  // the exact walled solution at t = 400 s, when the wall terms matter (release 0.8 m from a wall):
  // measured 0.018 % of the peak, the truth's own O(h^2) discretisation error (h = 0.025 m);
  // tolerance 0.5 % of the peak. The free-space puff misses by 290 % of the peak there (the
  // control below: the walls are what the sine series adds).
  PdeFieldOptions po;
  po.release_amplitude = 6000;
  po.release_x_m = 0.8;
  po.release_y_m = 2.2;
  po.release_sigma_m = 0.3;
  po.diffusivity_m2_s = 0.003;
  po.vx_m_s = -0.001;
  po.vy_m_s = 0.0015;
  PdeField truth(po);
  PuffOptions fo;
  fo.amplitude = po.release_amplitude;
  fo.x0_m = po.release_x_m;
  fo.y0_m = po.release_y_m;
  fo.sigma_m = po.release_sigma_m;
  fo.diffusivity_m2_s = po.diffusivity_m2_s;
  fo.vx_m_s = po.vx_m_s;
  fo.vy_m_s = po.vy_m_s;
  AnalyticPuff free_space(fo);
  SourceEstimator e(Options(kAdvection));
  const Eigen::VectorXd u =
      e.ToParameters(Eigen::Vector4d(po.release_amplitude, po.release_x_m, po.release_y_m, po.release_sigma_m),
                     Theta(po.diffusivity_m2_s, po.vx_m_s, po.vy_m_s));
  double peak = 0, worst = 0, worst_free = 0;
  for (double x = 0.1; x <= 3.4; x += 0.1)
    for (double y = 0.1; y <= 3.4; y += 0.1) {
      const double z = truth.Sample(x, y, 400.0).z;
      peak = std::max(peak, z);
      worst = std::max(worst, std::abs(e.Excess(u, x, y, 400.0) - z));
      worst_free = std::max(worst_free, std::abs(free_space.Sample(x, y, 400.0).z - z));
    }
  ASSERT_GT(peak, 30.0);  // a plume is left (about 70 ppm)
  RecordProperty("worst_over_peak", std::to_string(worst / peak));
  RecordProperty("free_space_over_peak", std::to_string(worst_free / peak));
  EXPECT_LT(worst, 5e-3 * peak);
  EXPECT_GT(worst_free, 3 * worst);  // the walls are what the sine series adds
}

TEST(Source, FitsNoiseFreeReadingsOfItsOwnModel) {
  // Readings of the model itself (no noise): the fit must find the parameters it was made with,
  // to the LM's convergence (1e-3 relative), from a first guess 40 % off in D and with v = 0.
  SourceOptions o = Options(kAdvection);
  SourceEstimator e(o);
  const Eigen::Vector4d rel(7000, 2.3, 1.2, 0.28);
  const ThetaVec th = Theta(0.0056, -0.002, 0.0025);
  const Eigen::VectorXd u = e.ToParameters(rel, th);
  SourceEstimator model(o);
  Feed(&e, 300, 0.0, 1, [&](double x, double y, double t) { return model.Excess(u, x, y, t); });
  ASSERT_TRUE(e.status().fitted);
  const ThetaVec got = e.theta();
  EXPECT_NEAR(got(0), th(0), 1e-3 * th(0));
  EXPECT_NEAR(got(1), th(1), 1e-3 * 0.0032);  // relative to |v|
  EXPECT_NEAR(got(2), th(2), 1e-3 * 0.0032);
  EXPECT_NEAR(e.release()(0), rel(0), 1e-3 * rel(0));
  EXPECT_NEAR(e.release()(1), rel(1), 1e-3);
  EXPECT_NEAR(e.release()(3), rel(3), 1e-3 * rel(3));
  EXPECT_EQ(e.status().misfit_steps, 0);
}

TEST(Source, ARestartSpreadOverStepsFitsAsWellAsOneAtOnce) {
  // Every restart amortised (restart_at_once_readings = 0: its starts polished 3 iterations per
  // step, as a real-time mapper runs a long record): the same noise-free readings must still be
  // fitted to 1e-3, and the restarts counted.
  SourceOptions o = Options(kAdvection);
  o.restart_at_once_readings = 0;
  SourceEstimator e(o), model(o);
  const Eigen::Vector4d rel(7000, 2.3, 1.2, 0.28);
  const ThetaVec th = Theta(0.0056, -0.002, 0.0025);
  const Eigen::VectorXd u = model.ToParameters(rel, th);
  Feed(&e, 300, 0.0, 1, [&](double x, double y, double t) { return model.Excess(u, x, y, t); });
  ASSERT_TRUE(e.status().fitted);
  EXPECT_GE(e.status().restarts, 3);
  EXPECT_GE(e.status().restarts_kept, 1);  // the first warm fit starts at the domain's centre
  EXPECT_NEAR(e.theta()(0), th(0), 1e-3 * th(0));
  EXPECT_NEAR(e.theta()(1), th(1), 1e-3 * 0.0032);
  EXPECT_NEAR(e.release()(1), rel(1), 1e-3);
}

TEST(Source, IdentifiesThetaFromTheSimulatedTruthWithinItsReportedStd) {
  // The simulated truth read with 20 ppm noise: D and v within 4 reported stds (the std is the
  // Gauss-Newton one scaled by the fit's chi^2), and within 3 % of D and 10 % of |v|.
  PdeFieldOptions po;
  po.release_amplitude = 8000;
  po.release_x_m = 1.3;
  po.release_y_m = 2.0;
  po.release_sigma_m = 0.25;
  po.diffusivity_m2_s = 0.004;
  po.vx_m_s = 0.002;
  po.vy_m_s = -0.001;
  PdeField truth(po);
  SourceEstimator e(Options(kAdvection));
  Feed(&e, 400, 20.0, 3, [&](double x, double y, double t) { return truth.Sample(x, y, t).z; });
  const ThetaVec got = e.theta(), want = Theta(po.diffusivity_m2_s, po.vx_m_s, po.vy_m_s);
  const ThetaMat c = e.theta_covariance();
  const double speed = std::hypot(po.vx_m_s, po.vy_m_s);
  EXPECT_NEAR(got(0), want(0), 0.03 * want(0));
  EXPECT_NEAR(got(1), want(1), 0.1 * speed);
  EXPECT_NEAR(got(2), want(2), 0.1 * speed);
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(got(i) - want(i)), 4 * std::sqrt(c(i, i))) << "term " << i;
  EXPECT_EQ(e.status().misfit_steps, 0);
  EXPECT_TRUE(e.FitWarning().empty());
}

TEST(Source, TwoReleasesFailTheFitCheckAndWarn) {
  // Two releases 2 m apart read with 10 ppm noise: one Gaussian cannot explain them (chi^2 per
  // reading far above 2); the one-release control above passes the same check.
  SourceOptions o = Options({Term::kLap});
  SourceEstimator model(o), e(o);
  ThetaVec th(1);
  th << 0.004;
  const Eigen::VectorXd a = model.ToParameters(Eigen::Vector4d(6000, 1.0, 1.75, 0.25), th);
  const Eigen::VectorXd b = model.ToParameters(Eigen::Vector4d(6000, 2.6, 1.75, 0.25), th);
  Feed(&e, 300, 10.0, 2,
       [&](double x, double y, double t) { return model.Excess(a, x, y, t) + model.Excess(b, x, y, t); });
  EXPECT_GT(e.status().misfit_steps, 0);
  EXPECT_GT(e.status().chi2_per_reading, o.misfit_chi2);
  EXPECT_NE(e.FitWarning().find("do not fit one Gaussian release"), std::string::npos) << e.FitWarning();
}

TEST(Source, MapIsAmbientWithZeroStdBeforeTheFirstFitThenFollowsThePlume) {
  SourceOptions o = Options({Term::kLap});
  o.ambient = 400;
  SourceEstimator e(o), model(o);
  const GridGeometry g = GridGeometry::Spanning(3.5, 3.5, 15, 15);
  std::vector<double> mean, sd;
  e.MapOn(g, &mean, &sd);
  for (size_t k = 0; k < mean.size(); ++k) {
    EXPECT_EQ(mean[k], 400.0);
    EXPECT_EQ(sd[k], 0.0);
  }
  ThetaVec th(1);
  th << 0.004;
  const Eigen::VectorXd u = model.ToParameters(Eigen::Vector4d(5000, 1.75, 1.75, 0.3), th);
  Feed(&e, 120, 15.0, 4, [&](double x, double y, double t) { return 400 + model.Excess(u, x, y, t); });
  e.MapOn(g, &mean, &sd);
  const size_t centre = 7 * 15 + 7;
  EXPECT_NEAR(mean[centre], 400 + model.Excess(u, 1.75, 1.75, 120.0), 0.02 * 5000);
  EXPECT_GT(sd[centre], 0.0);
  for (double m : mean) EXPECT_GE(m, 400.0);  // an excess over ambient is never below it
  const FieldSample p = e.Probe(2.25, 1.75);
  EXPECT_LT(p.zx, 0.0);  // downhill away from the release
}

TEST(Source, BadReadingsAreRefusedAndCountedNotStored) {
  SourceEstimator e(Options({Term::kLap}));
  e.Analyse({{NAN, 1, 1, 1}, {1, 1, INFINITY, 1}, {1, 1, 1, 0}, {-0.5, 1, 1, 1}, {1, 9, 1, 1}, {1, 1, 100, 5}});
  EXPECT_EQ(e.status().rejected_nonfinite, 3);
  EXPECT_EQ(e.status().rejected_outside, 2);
  EXPECT_EQ(e.status().assimilated, 1);
  EXPECT_FALSE(e.status().fitted);  // fewer than min_readings
}

TEST(Source, TheSameReadingsGiveTheSameBits) {
  auto run = [] {
    SourceEstimator e(Options(kAdvection)), model(Options(kAdvection));
    const Eigen::VectorXd u = model.ToParameters(Eigen::Vector4d(6000, 1.4, 2.2, 0.3), Theta(0.003, 0.001, 0.002));
    Feed(&e, 150, 20.0, 9, [&](double x, double y, double t) { return model.Excess(u, x, y, t); });
    return e.theta();
  };
  const ThetaVec a = run(), b = run();
  EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(double) * 3), 0);
}

TEST(Source, OptionsRefuseWhatTheModelCannotBe) {
  std::string why;
  EXPECT_TRUE(Options(kAdvection).IsValid(&why)) << why;
  EXPECT_FALSE(Options({Term::kZx}).IsValid(&why));
  EXPECT_THROW(SourceEstimator{Options({Term::kZx})}, std::invalid_argument);  // the constructor checks too
  EXPECT_NE(why.find("needs the term lap"), std::string::npos) << why;
  EXPECT_FALSE(Options({Term::kLap, Term::kGrad2}).IsValid(&why));
  EXPECT_NE(why.find("not supported"), std::string::npos) << why;
  SourceOptions o = Options({Term::kLap});
  o.quadrature = 101;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("quadrature"), std::string::npos) << why;
  o = Options({Term::kLap});
  o.iterations_per_step = 0;
  EXPECT_FALSE(o.IsValid(&why));
  o = Options({Term::kLap});
  o.polish_per_step = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("polish_per_step"), std::string::npos) << why;
}

}  // namespace
}  // namespace coplan

namespace coplan {
namespace {

SourceOptions LeakOptions(std::vector<Term> terms) {
  SourceOptions o = Options(std::move(terms));
  o.shape = SourceShape::kLeak;
  return o;
}

// The leak shape's solution (separable decays, quadrature coefficients) against the exact series
// of exact_field.hpp, derived on its own (each mode's time integral in closed form): a leak of
// rate 120 from t0 = 40 s in a wind, at points near and far and times before, at and after its
// start. Tolerance: 1e-6 of the field's largest value, far above both series' truncation (64
// modes against the exact series' 1e-7) and far below any figure the fit reports.
TEST(Source, ALeaksExcessIsTheExactSeriesOfAContinuousSource) {
  SourceEstimator e(LeakOptions(kAdvection));
  const Eigen::Vector4d rel(120, 2.2, 1.4, 0.15);
  const double t0 = 40;
  const Eigen::VectorXd u = e.ToParameters(rel, Theta(0.005, 0.002, -0.001), t0);
  ExactFieldOptions xo;
  xo.diffusivity_m2_s = 0.005;
  xo.vx_m_s = 0.002;
  xo.vy_m_s = -0.001;
  xo.sources.push_back({rel(0), rel(1), rel(2), rel(3), t0, 1e300});
  ExactField exact(xo);
  double peak = 0, worst = 0;
  for (double t : {10.0, 40.0, 41.0, 90.0, 300.0})
    for (double x : {0.3, 1.2, 2.2, 2.25, 3.1})
      for (double y : {0.4, 1.4, 1.5, 2.9}) {
        const double want = exact.Sample(x, y, t).z;
        peak = std::max(peak, std::abs(want));
        worst = std::max(worst, std::abs(e.Excess(u, x, y, t) - want));
      }
  EXPECT_GT(peak, 100);  // the leak has built up a plume
  EXPECT_LT(worst, 1e-6 * peak) << "worst " << worst << " of peak " << peak;
  EXPECT_EQ(e.Excess(u, 2.2, 1.4, 39.0), 0.0);  // nothing before it starts
}

// A leak read with 10 ppm noise for 400 steps: D, the rate, the place and the start within 4 of
// their reported std, D within 3 %, the place within 5 cm, and the fit passes its check.
TEST(Source, FitsALeaksRatePlaceAndStartWithinTheirStd) {
  ExactFieldOptions xo;
  xo.diffusivity_m2_s = 0.004;
  xo.sources.push_back({150, 1.3, 2.2, 0.12, 30, 1e300});
  ExactField truth(xo);
  SourceEstimator e(LeakOptions({Term::kLap}));
  Feed(&e, 400, 10.0, 5, [&](double x, double y, double t) { return truth.Sample(x, y, t).z; });
  ASSERT_TRUE(e.status().fitted);
  const Eigen::Vector4d r = e.release();
  const Eigen::VectorXd sd = e.release_std();
  const double d = e.theta()(0), dsd = std::sqrt(e.theta_covariance()(0, 0));
  EXPECT_NEAR(d, 0.004, 0.03 * 0.004);
  EXPECT_LT(std::abs(d - 0.004), 4 * dsd) << d << " +- " << dsd;
  EXPECT_LT(std::abs(r(0) - 150), 4 * sd(0)) << r(0) << " +- " << sd(0);
  EXPECT_LT(std::hypot(r(1) - 1.3, r(2) - 2.2), 0.05);
  EXPECT_LT(std::abs(r(1) - 1.3), 4 * sd(1));
  EXPECT_LT(std::abs(r(2) - 2.2), 4 * sd(2));
  EXPECT_LT(std::abs(e.leak_start() - 30), 4 * sd(4)) << e.leak_start() << " +- " << sd(4);
  EXPECT_TRUE(e.FitWarning().empty()) << e.FitWarning();
  EXPECT_LT(e.status().predictive_chi2, 2.0);
}

}  // namespace
}  // namespace coplan

namespace coplan {
namespace {

// A long record is thinned, not dropped: at max_readings every other reading of the older half
// goes, the fit still finds its own model's parameters (noise-free, 1e-3), and the count is kept.
TEST(Source, ALongRecordIsThinnedAndStillFits) {
  SourceOptions o = Options({Term::kLap});
  o.max_readings = 400;
  SourceEstimator e(o), model(o);
  ThetaVec th(1);
  th << 0.0045;
  const Eigen::VectorXd u = model.ToParameters(Eigen::Vector4d(7000, 2.1, 1.3, 0.3), th);
  Feed(&e, 300, 0.0, 1, [&](double x, double y, double t) { return model.Excess(u, x, y, t); });
  EXPECT_LE(e.stored(), 400u);
  EXPECT_GT(e.status().thinned, 0);
  EXPECT_EQ(e.status().assimilated, 1200);
  EXPECT_NEAR(e.theta()(0), th(0), 1e-3 * th(0));
  EXPECT_NEAR(e.release()(1), 2.1, 1e-3);
}

}  // namespace
}  // namespace coplan

namespace coplan {
namespace {

// A leak on from 30 s to 120 s and again from 180 s, read with 10 ppm noise for 300 steps: the
// switching shape (40 modes, as the identifier runs it) finds the stop and the restart within 4 of
// their std (and 10 s), D within 5 %, and fits at the end (chi^2 per reading in and out of sample;
// earlier steps, before the restart was seen, may misfit and are counted).
TEST(Source, FitsALeakThatStopsAndStartsAgain) {
  ExactFieldOptions xo;
  xo.diffusivity_m2_s = 0.004;
  xo.sources.push_back({150, 1.3, 2.2, 0.12, 30, 120});
  xo.sources.push_back({150, 1.3, 2.2, 0.12, 180, 1e300});
  ExactField truth(xo);
  SourceOptions o = LeakOptions({Term::kLap});
  o.shape = SourceShape::kSwitchingLeak;
  o.modes = 40;
  SourceEstimator e(o);
  Feed(&e, 300, 10.0, 5, [&](double x, double y, double t) { return truth.Sample(x, y, t).z; });
  ASSERT_TRUE(e.status().fitted);
  const Eigen::VectorXd sd = e.release_std();
  EXPECT_NEAR(e.theta()(0), 0.004, 0.05 * 0.004);
  EXPECT_NEAR(e.leak_stop(), 120, 10);
  EXPECT_NEAR(e.leak_restart(), 180, 10);
  EXPECT_LT(std::abs(e.leak_stop() - 120), 4 * sd(5)) << e.leak_stop() << " +- " << sd(5);
  EXPECT_LT(std::abs(e.leak_restart() - 180), 4 * sd(6)) << e.leak_restart() << " +- " << sd(6);
  EXPECT_LT(e.status().chi2_per_reading, 1.2);
  EXPECT_LT(e.status().predictive_chi2, 2.0);
  // It emits on [t0, t1) and from t2: none of the pause, all of a second after the restart.
  EXPECT_EQ(e.OnTime(e.leak_stop() + 1, e.leak_restart() - 1), 0.0);
  EXPECT_DOUBLE_EQ(e.OnTime(e.leak_restart() + 1, e.leak_restart() + 2), 1.0);
}

}  // namespace
}  // namespace coplan
