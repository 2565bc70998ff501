// coplan-baselines as the benchmark script runs it: every method scores a short run, and bad
// input exits 2 naming the option.
#include <gtest/gtest.h>

#include "../run_test_util.hpp"

namespace {

using namespace coplan::testing;

const std::string kBaselines = kBin + "coplan-baselines";

// The thin-plate spline takes its sensor positions from ../shared/data (the lab testbed's
// recording), which a clone without the shared folder does not have.
bool LayoutPresent() {
  return std::ifstream(std::string(COPLAN_SOURCE_DIR) + "/../shared/data/example_grid.csv").good();
}

TEST(CoplanBaselines, EveryMethodScoresAShortRun) {
  const std::string out = ::testing::TempDir() + "/coplan_baselines.json";
  std::vector<std::string> methods = {"coplan", "grid_kf", "gp"};
  std::string args =
      " --grid-kf-nodes 15 --gp-every 5 --set time.steps=40 --method coplan --method grid_kf --method gp";
  if (LayoutPresent()) {
    methods.push_back("tps");
    args += " --method tps --layout " + kScenarios + "sensor_grid.json";
  }
  ASSERT_EQ(Shell(kBaselines + " --config " + kScenarios + "default.json --out " + out + args), 0);
  const auto j = ReadJson(out);
  EXPECT_EQ(j["steps"], 40);
  for (const auto& m : methods) {
    ASSERT_TRUE(j["methods"].contains(m)) << m;
    const double rel = j["methods"][m]["final_rel"];
    EXPECT_TRUE(std::isfinite(rel) && rel >= 0) << m;
    EXPECT_GT(j["methods"][m]["ms_per_step"].get<double>(), 0) << m;
  }
  EXPECT_EQ(j["methods"]["gp"]["scored_steps"], 8 + 1);  // steps 0, 5, ..., 35 and the last
  // The oracle (true PDE, grid filter) beats a map of ambient everywhere already after 40 steps.
  EXPECT_LT(j["methods"]["grid_kf"]["mean_rel"].get<double>(), 1.0);
}

TEST(CoplanBaselines, BadInputExitsTwo) {
  const std::string base = kBaselines + " --config " + kScenarios + "default.json --out /tmp/x.json";
  EXPECT_EQ(Shell(base + " --method kriging"), 2);
  EXPECT_EQ(Shell(base + " --method tps"), 2);                                          // no --layout
  EXPECT_EQ(Shell(base + " --method tps --layout " + kScenarios + "default.json"), 2);  // not a sensor grid
  EXPECT_EQ(Shell(base + " --grid-kf-nodes 99"), 2);
}

}  // namespace
