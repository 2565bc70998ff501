// coplan-sim as a user runs it: exit codes, outputs, determinism.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

const std::string kSim = std::string(COPLAN_BINARY_DIR) + "/bin/coplan-sim";
const std::string kScenarios = std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/";

int RunSim(const std::string& args, std::string* err = nullptr) {
  const std::string errfile = ::testing::TempDir() + "/coplan_cli_err.txt";
  const int rc = std::system((kSim + " " + args + " 2>" + errfile + " >/dev/null").c_str());
  if (err) {
    std::ifstream in(errfile);
    std::stringstream ss;
    ss << in.rdbuf();
    *err = ss.str();
  }
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string Slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(CoplanSim, HelpAndVersionExitZero) {
  EXPECT_EQ(RunSim("--help"), 0);
  EXPECT_EQ(RunSim("--version"), 0);
}

TEST(CoplanSim, BadInputExitsTwoNamingTheCulprit) {
  const std::string out = ::testing::TempDir() + "/coplan_bad";
  std::string err;
  EXPECT_EQ(RunSim("--config " + kScenarios + "default.json --out " + out + " --set planner.gain_x=-1", &err), 2);
  EXPECT_NE(err.find("planner.gain_x"), std::string::npos) << err;
  EXPECT_EQ(RunSim("--config " + kScenarios + "default.json --out " + out + " --set formations.0.offsets.0.x_m=0.3 --set time.stepz=1", &err), 2);
  EXPECT_NE(err.find("stepz"), std::string::npos) << err;
  EXPECT_EQ(RunSim("--config /nonexistent.json --out " + out, &err), 2);
  EXPECT_EQ(RunSim("--bogus-flag", &err), 2);
  const std::string bad = ::testing::TempDir() + "/coplan_bad.json";
  std::ofstream(bad) << "{\"time\": {\"steps\": 5}, \"fusion\": {\"mode\": \"telepathy\"}}";
  EXPECT_EQ(RunSim("--config " + bad + " --out " + out, &err), 2);
  EXPECT_NE(err.find("fusion.mode"), std::string::npos) << err;
}

TEST(CoplanSim, WritesTraceAndSummaryDeterministically) {
  const std::string a = ::testing::TempDir() + "/coplan_run_a", b = ::testing::TempDir() + "/coplan_run_b";
  ASSERT_EQ(RunSim("--config " + kScenarios + "advection.json --out " + a + " --set time.steps=60 --quiet --no-figures"), 0);
  ASSERT_EQ(RunSim("--config " + kScenarios + "advection.json --out " + b + " --set time.steps=60 --quiet --no-figures"), 0);
  const std::string ta = Slurp(a + "/trace.csv");
  EXPECT_EQ(ta, Slurp(b + "/trace.csv"));
  EXPECT_EQ(ta.substr(0, ta.find('\n')),
            "step,t_s,formation,center_x_m,center_y_m,z_hat,z_bar,error,rmse,rmse_rel,theta_lap,theta_z_x,theta_z_y");
  EXPECT_EQ(std::count(ta.begin(), ta.end(), '\n'), 61);
  const std::string s = Slurp(a + "/summary.json");
  for (const char* key : {"\"steps\": 60", "\"terms\"", "\"theta\"", "\"estimate\"", "\"truth\"", "\"initial\"", "\"final_rel\"", "\"wall_s\""})
    EXPECT_NE(s.find(key), std::string::npos) << key;
}

}  // namespace
