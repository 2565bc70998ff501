// coplan-sim in consensus mode (fusion.mode = consensus): one filter share per agent, no central
// node in the fusion.
#include <gtest/gtest.h>

#include "../run_test_util.hpp"

namespace {

using namespace coplan::testing;

constexpr double kD = 0.004;
constexpr double kDTol = 0.10;             // the estimation-core tolerance on D (noisy default)
constexpr double kDisagreementPpm = 20.0;  // stated bound: below one reading's noise sigma
constexpr double kEqualRel = 1e-6;         // complete graph against the central filter

std::string RunSim(const std::string& name, const std::string& sets) {
  const std::string out = ::testing::TempDir() + "/coplan_consensus_" + name;
  EXPECT_EQ(
      Shell(kBin + "coplan-sim --quiet --no-figures --config " + kScenarios + "default.json --out " + out + " " + sets),
      0);
  return out;
}

const std::string kRing3 = "--set fusion.mode=consensus --set fusion.graph=ring --set fusion.consensus_iterations=3";

TEST(Consensus, RingOfFourWithThreeIterationsIdentifiesDAndSharesAgree) {
  const auto s = Summary(RunSim("ring3", kRing3));
  const double d = s["theta"]["lap"]["estimate"];
  EXPECT_LE(std::abs(d - kD) / kD, kDTol) << d;
  const double dis = s["consensus_max_disagreement_z"];
  std::cout << "[ figures  ] ring L=3: D-hat " << d << ", final_rel " << s["rmse"]["final_rel"]
            << ", largest disagreement " << dis << " ppm\n";
  EXPECT_LT(dis, kDisagreementPpm);
  EXPECT_GT(dis, 0.0) << "a ring with three iterations does not average exactly";
  EXPECT_LE(s["rmse"]["final_rel"].get<double>(), 0.5);
}

TEST(Consensus, CompleteGraphEqualsTheCentralFilter) {
  const std::string c = RunSim("central", "");
  const std::string a =
      RunSim("all1", "--set fusion.mode=consensus --set fusion.graph=all --set fusion.consensus_iterations=1");
  const double dc = Summary(c)["theta"]["lap"]["estimate"], da = Summary(a)["theta"]["lap"]["estimate"];
  EXPECT_NEAR(da, dc, kEqualRel * dc);
  const auto x = ReadCsv(c + "/trace.csv"), y = ReadCsv(a + "/trace.csv");
  ASSERT_EQ(x.size(), y.size());
  size_t col = 0;
  while (col < x[0].size() && x[0][col] != "z_hat") ++col;
  ASSERT_LT(col, x[0].size());
  for (size_t r = 1; r < x.size(); ++r) {
    const double u = std::stod(x[r][col]), v = std::stod(y[r][col]);
    ASSERT_NEAR(v, u, kEqualRel * std::max(1.0, std::abs(u))) << "row " << r;
  }
}

TEST(Consensus, DisconnectedOrUnknownAgentGraphIsRefused) {
  const std::string base = kBin + "coplan-sim --quiet --no-figures --config " + kScenarios + "default.json --out " +
                           ::testing::TempDir() + "/coplan_consensus_bad --set fusion.mode=consensus";
  EXPECT_EQ(Shell(base + " --set fusion.graph=0-1,2-3"), 2);
  EXPECT_EQ(Shell(base + " --set fusion.graph=0-1,1-2,2-9"), 2);
  EXPECT_EQ(Shell(base + " --set fusion.graph=star"), 2);
  EXPECT_EQ(Shell(base + " --set fusion.consensus_iterations=0"), 2);
  const std::string err = ::testing::TempDir() + "/coplan_consensus_err.txt";
  std::system((base + " --set fusion.graph=0-1,2-3 2> " + err).c_str());
  std::ifstream in(err);
  const std::string msg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(msg.find("fusion.graph"), std::string::npos) << msg;
  EXPECT_NE(msg.find("disconnected"), std::string::npos) << msg;
}

}  // namespace
