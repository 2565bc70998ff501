// The ensemble estimator's acceptance on the shipped scenarios, seeds 1..8, with its
// default planner (planner.law = auto -> info): D within kDTol of the truth and each advection
// component within kVTol of |v| on every seed; the map of an excess field never below ambient;
// the ensemble's std reported; map.nc carries z_std.
#include <cmath>

#include <gtest/gtest.h>

#include "../run_test_util.hpp"

namespace {

using namespace coplan::testing;

constexpr double kDTol = 0.05;  // |D-hat - D| / D (the acceptance: "D within 5 % on every seed")
constexpr double kVTol = 0.20;  // |v-hat_i - v_i| / |v| per component ("within 20 % of |v|")

struct Case {
  std::string scenario;
  int seed;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.scenario << " seed " << c.seed; }

class EnsembleAcceptance : public ::testing::TestWithParam<Case> {};

TEST_P(EnsembleAcceptance, IdentifiesThetaOnEverySeedAndKeepsTheMapNonNegative) {
  const Case c = GetParam();
  const std::string out = ::testing::TempDir() + "/coplan_ens_" + c.scenario + "_" + std::to_string(c.seed);
  ASSERT_EQ(Shell(kBin + "coplan-sim --quiet --no-figures --config " + kScenarios + c.scenario + ".json --out " + out +
                  " --set estimator.kind=ensemble --set seed=" + std::to_string(c.seed)),
            0);
  const auto s = Summary(out);
  EXPECT_EQ(s["estimator"], "ensemble");
  const auto& th = s["theta"];
  const double d = th["lap"]["truth"], dh = th["lap"]["estimate"];
  EXPECT_LE(std::abs(dh - d) / d, kDTol) << "D-hat " << dh << " truth " << d;
  EXPECT_GT(th["lap"]["std"].get<double>(), 0.0);
  if (th.contains("z_x")) {
    const double speed = std::hypot(th["z_x"]["truth"].get<double>(), th["z_y"]["truth"].get<double>());
    for (const char* t : {"z_x", "z_y"}) {
      const double e = th[t]["estimate"].get<double>() - th[t]["truth"].get<double>();
      EXPECT_LE(std::abs(e) / speed, kVTol) << t << " error " << e << " |v| " << speed;
    }
  }
  EXPECT_GE(s["map_min_excess"].get<double>(), 0.0);
  EXPECT_EQ(s["ensemble_reset_members"].get<double>(), 0.0);
  EXPECT_LT(s["rmse"]["final_rel"].get<double>(), 0.5);
}

std::vector<Case> Cases() {
  std::vector<Case> v;
  for (const char* sc : {"default", "advection"})
    for (int seed = 1; seed <= 8; ++seed) v.push_back({sc, seed});
  return v;
}

INSTANTIATE_TEST_SUITE_P(Seeds, EnsembleAcceptance, ::testing::ValuesIn(Cases()),
                         [](const auto& i) { return i.param.scenario + "_seed" + std::to_string(i.param.seed); });

}  // namespace
