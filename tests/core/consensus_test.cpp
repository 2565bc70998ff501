#include <cmath>

#include <gtest/gtest.h>

#include "coplan/consensus_fusion.hpp"
#include "coplan/field_source.hpp"
#include "coplan/sensor.hpp"

namespace coplan {
namespace {

TEST(CommGraph, ParsesTheNamedGraphsAndEdgeLists) {
  CommGraph g;
  std::string why;
  ASSERT_TRUE(CommGraph::Parse("all", 4, &g, &why)) << why;
  EXPECT_EQ(g.neighbours(0).size(), 3u);
  ASSERT_TRUE(CommGraph::Parse("ring", 4, &g, &why)) << why;
  EXPECT_EQ(g.neighbours(0), (std::vector<int>{1, 3}));
  ASSERT_TRUE(CommGraph::Parse("line", 4, &g, &why)) << why;
  EXPECT_EQ(g.neighbours(0), (std::vector<int>{1}));
  ASSERT_TRUE(CommGraph::Parse("0-1,1-2,2-3,3-1", 4, &g, &why)) << why;
  EXPECT_EQ(g.neighbours(1).size(), 3u);
  // Metropolis weights: rows sum to one, symmetric.
  for (int i = 0; i < 4; ++i) {
    double row = g.Weight(i, i);
    for (int j : g.neighbours(i)) {
      row += g.Weight(i, j);
      EXPECT_DOUBLE_EQ(g.Weight(i, j), g.Weight(j, i));
    }
    EXPECT_NEAR(row, 1.0, 1e-15);
  }
}

TEST(CommGraph, RefusesDisconnectedUnknownAgentsAndMalformedEdges) {
  CommGraph g;
  std::string why;
  EXPECT_FALSE(CommGraph::Parse("0-1,2-3", 4, &g, &why));
  EXPECT_NE(why.find("disconnected"), std::string::npos) << why;
  EXPECT_FALSE(CommGraph::Parse("0-1,1-2,2-7", 4, &g, &why));
  EXPECT_NE(why.find("outside 0..3"), std::string::npos) << why;
  EXPECT_FALSE(CommGraph::Parse("0-1,1-1", 4, &g, &why));
  EXPECT_FALSE(CommGraph::Parse("0-1,1:2", 4, &g, &why));
  EXPECT_FALSE(CommGraph::Parse("star", 4, &g, &why));
}

// A moving formation in the analytic puff with 20 ppm noise: the same readings into the central
// filter and into the consensus shares.
struct PuffRun {
  AnalyticPuff puff{PuffOptions{}};
  std::vector<Eigen::Vector2d> off = {{0, 0}, {0.3, 0}, {-0.15, 0.26}, {-0.15, -0.26}};
  GaussianStream noise{11};
  std::vector<Eigen::Vector2d> pos = std::vector<Eigen::Vector2d>(4);
  std::vector<double> rd = std::vector<double>(4);
  void Fill(int k) {
    const Eigen::Vector2d c(0.8 + 0.02 * (k / 2) * std::cos(0.01 * k), 1.0 + 0.015 * (k / 2));
    for (size_t i = 0; i < 4; ++i) {
      pos[i] = c + off[i];
      rd[i] = puff.Sample(pos[i].x(), pos[i].y(), k).z + 20 * noise.Next();
      if (k == 150 && i == 2) rd[i] += 5000;  // one gross outlier: gated out by both filters
    }
  }
};

TEST(ConsensusFusion, OnTheCompleteGraphEveryShareEqualsTheCentralFilter) {
  CooperativeKfOptions ko;
  RlsOptions ro;
  const std::vector<Term> terms = {Term::kLap};
  CommGraph g;
  ASSERT_TRUE(CommGraph::Parse("all", 4, &g, nullptr));
  FormationFusion central(ko, terms, ro);
  ConsensusFusion cons(ko, terms, ro, g, 1, PuffRun().off);  // Metropolis on the complete graph: exact in one iteration
  PuffRun r;
  // Round-off: the information-form batch update against the central sequential Joseph updates,
  // accumulated over 300 steps; the acceptance bound.
  constexpr double kRel = 1e-6;
  for (int k = 0; k < 300; ++k) {
    r.Fill(k);
    central.Step(r.pos, r.rd);
    cons.Step(r.pos, r.rd);
    for (int i = 0; i < 4; ++i) {
      const auto& a = central.estimate().q_now;
      const auto& b = cons.estimate(i).q_now;
      for (int c = 0; c < 6; ++c)
        ASSERT_NEAR(b(c), a(c), kRel * std::max(1.0, std::abs(a(c))))
            << "step " << k << " share " << i << " component " << c;
    }
  }
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(cons.rls(i).theta()(0), central.rls().theta()(0), kRel * std::abs(central.rls().theta()(0)));
  EXPECT_LT(cons.Disagreement(), 1e-9 * std::abs(central.estimate().q_now(0)) + 1e-9);
}

// On a ring with three iterations the shares differ, by a bounded amount, and each still tracks
// the field.
TEST(ConsensusFusion, OnARingWithThreeIterationsSharesStayClose) {
  CooperativeKfOptions ko;
  RlsOptions ro;
  CommGraph g;
  ASSERT_TRUE(CommGraph::Parse("ring", 4, &g, nullptr));
  ConsensusFusion cons(ko, {Term::kLap}, ro, g, 3, PuffRun().off);
  FormationFusion central(ko, {Term::kLap}, ro);
  PuffRun r;
  double worst = 0, worst_central_gap = 0;
  for (int k = 0; k < 300; ++k) {
    r.Fill(k);
    central.Step(r.pos, r.rd);
    cons.Step(r.pos, r.rd);
    if (k < 5) continue;  // the shares start from different first readings' averages
    worst = std::max(worst, cons.Disagreement());
    for (int i = 0; i < 4; ++i)
      worst_central_gap =
          std::max(worst_central_gap, std::abs(cons.estimate(i).q_now(0) - central.estimate().q_now(0)));
  }
  std::cout << "[ figures  ] ring L=3: largest disagreement " << worst << " ppm, largest gap to central "
            << worst_central_gap << " ppm\n";
  constexpr double kDisagreementPpm = 20.0;  // the sensor noise sigma: shares differ by less than one reading's noise
  EXPECT_LT(worst, kDisagreementPpm);
  EXPECT_LT(worst_central_gap, 2 * kDisagreementPpm);
}

}  // namespace
}  // namespace coplan
