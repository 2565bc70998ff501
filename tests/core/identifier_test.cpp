// The ensemble's identifier (mapper/core/release_identifier.hpp) and what the ensemble does with
// it: a puff is a puff (the members left alone), a leak is a leak (theta, the map and the source's
// density the leak fit's), and readings of neither shape are said.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "coplan/ensemble.hpp"
#include "coplan/exact_field.hpp"
#include "coplan/release_identifier.hpp"

namespace coplan {
namespace {

constexpr double kPi = 3.14159265358979323846;

EnsembleOptions Options() {
  EnsembleOptions o;
  o.grid = GridGeometry::Spanning(3.5, 3.5, 24, 24);
  o.members = 40;
  o.seed = 3;
  return o;
}

// A formation of 4 agents 0.3 m about a centre circling the domain's middle, read every step.
template <class F>
void Feed(EnsembleEstimator* e, int steps, double noise, F f) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < steps; ++k) {
    const double t = k * 1.0, a = 2 * kPi * k / 300.0;
    const double cx = 1.75 + 0.8 * std::cos(a), cy = 1.75 + 0.8 * std::sin(a);
    std::vector<RawReading> r;
    for (int i = 0; i < 4; ++i) {
      const double x = cx + 0.3 * std::cos(kPi / 2 * i), y = cy + 0.3 * std::sin(kPi / 2 * i);
      r.push_back({x, y, f(x, y, t) + noise * n(rng), noise});
    }
    e->Analyse(r);
    e->Forecast();
  }
}

using M = ReleaseIdentifier::Model;

TEST(Identifier, AMembersPuffIsLeftToTheMembers) {
  ExactFieldOptions xo;
  xo.diffusivity_m2_s = 0.004;
  xo.releases.push_back({6000, 1.4, 2.0, 0.3});
  ExactField truth(xo);
  EnsembleOptions o = Options(), off = Options();
  off.identifier.enabled = false;
  EnsembleEstimator with(o), without(off);
  auto f = [&](double x, double y, double t) { return truth.Sample(x, y, t).z; };
  Feed(&with, 250, 10.0, f);
  Feed(&without, 250, 10.0, f);
  ASSERT_NE(with.identifier(), nullptr);
  EXPECT_EQ(with.identifier()->model(), M::kPuff);
  EXPECT_FALSE(with.identifier()->leak().status().fitted && with.leak_identified());
  // The members are the same to the bit with and without the identifier beside them.
  EXPECT_EQ(with.theta()(0), without.theta()(0));
  EXPECT_TRUE(with.state() == without.state());
  EXPECT_EQ(without.identifier(), nullptr);
}

TEST(Identifier, ALeakStandsInForTheMembers) {
  ExactFieldOptions xo;
  xo.diffusivity_m2_s = 0.003;
  xo.sources.push_back({150, 1.3, 2.2, 0.12, 20, 1e300});
  ExactField truth(xo);
  EnsembleEstimator e(Options());
  Feed(&e, 300, 10.0, [&](double x, double y, double t) { return truth.Sample(x, y, t).z; });
  ASSERT_EQ(e.identifier()->model(), M::kLeak) << e.ConsistencyProblem();
  ASSERT_TRUE(e.leak_identified());
  const SourceEstimator& leak = e.identifier()->leak();
  EXPECT_EQ(e.theta()(0), leak.theta()(0));
  EXPECT_EQ(e.theta_covariance()(0, 0), leak.theta_covariance()(0, 0));
  EXPECT_NEAR(e.theta()(0), 0.003, 0.05 * 0.003);
  // The members' theta rows follow the fit: their mean log D within 3 of the fit's std of log D.
  const auto u = e.state().row(e.cells());
  EXPECT_NEAR(std::exp(u.mean()), leak.theta()(0), 3 * std::sqrt(leak.theta_covariance()(0, 0)));
  // The map is the fit's.
  const GridGeometry g = GridGeometry::Spanning(3.5, 3.5, 15, 15);
  std::vector<double> a, b;
  e.MapOn(g, &a, nullptr);
  leak.MapOn(g, &b, nullptr);
  EXPECT_EQ(a, b);
  // The source's density: a probability (integrates to 1 over the grid within 1 %: the place is
  // known to millimetres, the cell adds its own variance), highest at the node nearest the leak.
  std::vector<double> p;
  e.SourceDensity(g, &p);
  double sum = 0;
  size_t best = 0;
  for (size_t k = 0; k < p.size(); ++k) {
    sum += p[k] * g.dx * g.dy;
    if (p[k] > p[best]) best = k;
  }
  EXPECT_NEAR(sum, 1.0, 0.01);
  EXPECT_LT(std::hypot(g.x(static_cast<int>(best) % g.nx) - 1.3, g.y(static_cast<int>(best) / g.nx) - 2.2),
            std::hypot(g.dx, g.dy));
  EXPECT_TRUE(e.ConsistencyProblem().empty()) << e.ConsistencyProblem();
}

TEST(Identifier, ReadingsOfNeitherShapeAreSaid) {
  // Two puffs 2 m apart: neither one release nor one leak fits them.
  ExactFieldOptions xo;
  xo.diffusivity_m2_s = 0.004;
  xo.releases.push_back({6000, 0.9, 1.75, 0.25});
  xo.releases.push_back({6000, 2.6, 1.75, 0.25});
  ExactField truth(xo);
  EnsembleEstimator e(Options());
  Feed(&e, 250, 10.0, [&](double x, double y, double t) { return truth.Sample(x, y, t).z; });
  EXPECT_EQ(e.identifier()->model(), M::kNone);
  EXPECT_FALSE(e.identifier()->Problem().empty());
  EXPECT_NE(e.ConsistencyProblem().find("fit neither one release at t = 0"), std::string::npos)
      << e.ConsistencyProblem();
}

TEST(Identifier, OptionsRefuseWhatTheFitsCannotBe) {
  EnsembleOptions o = Options();
  std::string why;
  o.identifier.trust_chi2 = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("trust_chi2"), std::string::npos) << why;
  o = Options();
  o.identifier.leak_modes = 2;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("leak_modes"), std::string::npos) << why;
  o.identifier.enabled = false;
  EXPECT_TRUE(o.IsValid(&why)) << why;
}

}  // namespace
}  // namespace coplan
