#include "coplan/observer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "coplan/field_source.hpp"
#include "coplan/mapper_core.hpp"

namespace coplan {
namespace {

ObserverOptions Options() {
  ObserverOptions o;
  o.grid = GridGeometry::Spanning(6.0, 6.0, 121, 121);
  return o;
}

std::vector<double> Sampled(const GridGeometry& g, AnalyticPuff& p, double t) {
  std::vector<double> v(g.size());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) v[j * g.nx + i] = p.Sample(g.x(i), g.y(j), t).z;
  return v;
}

TEST(GlobalObserver, PropagatesTheAnalyticSolutionWithTheTrueModel) {
  PuffOptions po;
  po.x0_m = po.y0_m = 3.0;
  po.sigma_m = 0.3;
  po.vx_m_s = 0.003;
  AnalyticPuff puff(po);
  ObserverOptions o = Options();
  GlobalObserver obs(o);
  ASSERT_TRUE(obs.SetValues(Sampled(o.grid, puff, 10.0)));
  const std::vector<Term> terms = {Term::kLap, Term::kZx};
  ThetaVec th(2);
  th << po.diffusivity_m2_s, -po.vx_m_s;
  for (int k = 0; k < 30; ++k) obs.Step(terms, th, {});
  // dx = 0.05, sigma >= 0.3: FD error ~ (dx/sigma)^2/12 of the peak ~ 0.2 %; allow 1 %.
  constexpr double kRel = 1e-2;
  const auto truth = Sampled(o.grid, puff, 40.0);  // the plume stays 4.7 sigma from the walls
  const double peak = *std::max_element(truth.begin(), truth.end());
  double worst = 0;
  for (size_t c = 0; c < truth.size(); ++c) worst = std::max(worst, std::abs(truth[c] - obs.values()[c]));
  EXPECT_LT(worst, kRel * peak);
  EXPECT_GT(obs.last_substeps(), 1);
}

TEST(GlobalObserver, InjectionWithUnitGainSetsTheCentreToTheEstimate) {
  ObserverOptions o = Options();
  o.gain = 1.0;
  GlobalObserver obs(o);
  Injection in;
  in.center = Eigen::Vector2d(1.5, 2.5);  // a grid node (dx = 0.05)
  in.z = 321.0;
  in.zx = 10.0;
  ThetaVec th = ThetaVec::Zero(1);  // no propagation: only the injection acts
  obs.Step({Term::kLap}, th, {in});
  EXPECT_NEAR(obs.Probe(1.5, 2.5).z, 321.0, 1e-9);
  EXPECT_DOUBLE_EQ(obs.Probe(3.5, 0.5).z, 0.0);  // outside the kernel support: untouched
}

TEST(GlobalObserver, StaysBoundedWithAHugeOrInvalidDiffusivity) {
  ObserverOptions o = Options();
  GlobalObserver obs(o);
  Injection in;
  in.center = Eigen::Vector2d(3.0, 3.0);
  in.z = 1000.0;
  obs.Step({Term::kLap}, ThetaVec::Zero(1), {in});
  ThetaVec th(1);
  th << 5.0;  // clamped to max_diffusivity; sub-stepping keeps it stable
  for (int k = 0; k < 20; ++k) obs.Step({Term::kLap}, th, {});
  th << std::nan("");
  obs.Step({Term::kLap}, th, {});
  for (double v : obs.values()) {
    ASSERT_TRUE(std::isfinite(v));
    EXPECT_LE(v, 1000.0 + 1e-9);  // maximum principle
    EXPECT_GE(v, -1e-9);
  }
}

TEST(ObserverOptions, RefusesAnUnstableFixedSubstepCount) {
  ObserverOptions o = Options();
  o.substeps = 1;
  o.max_diffusivity = 0.05;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("unstable"), std::string::npos) << why;
  o.substeps = GlobalObserver::RequiredSubsteps(o, 0.05);
  EXPECT_TRUE(o.IsValid(&why)) << why;
}

TEST(CombineParameters, FusesInformationWeightedAndGivesTheFusedCovariance) {
  // Two formations, independent estimates: fused = (I1 + I2)^-1 (I1 t1 + I2 t2); its covariance
  // is (I1 + I2)^-1 when each formation's covariance is right, and W (I1 R1 I1 + I2 R2 I2) W when
  // formation f's true covariance is R_f.
  ThetaVec t1(2), t2(2);
  t1 << 1.0, 2.0;
  t2 << 3.0, -2.0;
  ThetaMat c1 = ThetaMat::Zero(2, 2), c2 = ThetaMat::Zero(2, 2);
  c1.diagonal() << 1.0, 4.0;
  c2.diagonal() << 3.0, 4.0;
  ThetaVec out;
  CombineParameters({t1, t2}, {c1, c2}, &out);
  constexpr double kRoundOff = 1e-12;
  EXPECT_NEAR(out(0), (1.0 * 1 + 3.0 / 3) / (1 + 1.0 / 3), kRoundOff);  // 1.5
  EXPECT_NEAR(out(1), 0.0, kRoundOff);
  ThetaMat cov = CombineRobustCovariance({t1, t2}, {c1, c2}, {c1, c2});
  EXPECT_NEAR(cov(0, 0), 1.0 / (1 + 1.0 / 3), kRoundOff);  // 0.75
  EXPECT_NEAR(cov(1, 1), 2.0, kRoundOff);
  EXPECT_NEAR(cov(0, 1), 0.0, kRoundOff);
  // Formation 1's estimate really 4x as uncertain: var = 0.75^2 (1 * 4 + 3 / 9) = 2.4375 on x.
  cov = CombineRobustCovariance({t1, t2}, {c1, c2}, {4.0 * c1, c2});
  EXPECT_NEAR(cov(0, 0), 0.75 * 0.75 * (4.0 + 3.0 / 9.0), kRoundOff);
  // One formation: its own estimate and robust covariance.
  CombineParameters({t2}, {c2}, &out);
  EXPECT_EQ(out, t2);
  EXPECT_EQ(CombineRobustCovariance({t2}, {c2}, {2.0 * c2}), 2.0 * c2);
}

}  // namespace
}  // namespace coplan

namespace coplan {
namespace {

// Scores cannot lie: a NaN or Inf in the map or the truth, or no node scored, is no score.
TEST(ScoreGrid, NonFiniteValuesOrNothingScoredGiveNaNNeverZero) {
  const std::vector<double> truth = {0, 10, 20, 30}, map = {0, 10, 20, 30};
  EXPECT_EQ(ScoreGrid(map, truth, 0).rmse_rel, 0.0);  // a perfect map
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (double bad : {nan, inf, -inf, 1e300}) {
    std::vector<double> t = truth, m = map;
    t[1] = bad;
    EXPECT_TRUE(std::isnan(ScoreGrid(map, t, 0).rmse_rel)) << bad;
    m[2] = bad;
    EXPECT_TRUE(std::isnan(ScoreGrid(m, truth, 0).rmse)) << bad;
  }
  const std::vector<char> none(4, 0), two = {0, 1, 1, 0};
  EXPECT_TRUE(std::isnan(ScoreGrid(map, truth, 0, &none).rmse_rel));
  // The mask: only nodes 1 and 2 (truth 10, 20; map off by 3 at node 3, which is not scored).
  std::vector<double> m = map;
  m[3] = 33;
  m[1] = 13;
  const MapScore s = ScoreGrid(m, truth, 0, &two);
  EXPECT_NEAR(s.rmse, std::sqrt(9.0 / 2), 1e-12);
  EXPECT_NEAR(s.rmse_rel, std::sqrt(9.0 / 2) / std::sqrt((100.0 + 400.0) / 2), 1e-12);
}

// A truth with no excess (before a leak starts) has nothing to score a map against: the relative
// score is undefined and says so, never a number like 1e300; the absolute RMSE stays.
TEST(ScoreGrid, AnEmptyTruthHasNoRelativeScore) {
  const std::vector<double> ambient_truth = {400, 400, 400, 400}, map = {400, 410, 400, 400};
  const MapScore s = ScoreGrid(map, ambient_truth, 400);
  EXPECT_TRUE(s.empty_truth);
  EXPECT_TRUE(std::isnan(s.rmse_rel));
  EXPECT_DOUBLE_EQ(s.rmse, 5.0);  // sqrt(100 / 4)
  // Just above the threshold it is a truth again, scored relative to its own excess.
  const std::vector<double> faint = {400, 400 + 4 * kEmptyTruthRms, 400, 400};
  const MapScore f = ScoreGrid(faint, faint, 400);
  EXPECT_FALSE(f.empty_truth);
  EXPECT_EQ(f.rmse_rel, 0.0);
}

}  // namespace
}  // namespace coplan
