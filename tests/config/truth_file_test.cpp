// The shared truth's file (truth_file.hpp): what it gives is what each process would simulate,
// and a file that is not for this scenario's truth is refused naming the file and the reason.
#include "coplan/truth_file.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "coplan/mission_config.hpp"
#include "coplan/process.hpp"

namespace coplan {
namespace {

// A small simulated truth (41 x 41 nodes) so that a file of a few frames is quick to write.
config::Scenario Small(const std::string& extra = "") {
  return ParseScenarioJson(
      R"({"time": {"ts_s": 1.0, "steps": 6}, "field": {"kind": "pde", "solver": "finite_difference", "nx": 41, "ny": 41, "diffusivity_m2_s": 0.004)" +
          extra + "}}",
      "t.json");
}

class TruthFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        ::testing::TempDir() + "/coplan_truth_file_" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  // The InputError's message of attaching path to scenario s ("" when it was accepted).
  static std::string Refusal(const config::Scenario& s, const std::string& path) {
    try {
      MakeFieldSource(s, path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  std::string dir_;
};

TEST_F(TruthFile, GivesTheSamplesOfTheSimulationItWasWrittenFrom) {
  const config::Scenario s = Small();
  const std::string path = dir_ + "/truth.bin";
  WriteTruthFile(s, 5, path);
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
  auto simulated = MakeFieldSource(s);
  auto shared = MakeFieldSource(s, path);
  for (const double t : {0.0, 2.0, 3.5, 4.0, 7.0})  // 7: past the file's frames, simulated on
    EXPECT_EQ(simulated->Sample(2.2, 1.4, t).z, shared->Sample(2.2, 1.4, t).z) << "t = " << t;
}

TEST_F(TruthFile, RefusesAFileOfAnotherTruthNamingWhatDiffers) {
  const std::string path = dir_ + "/truth.bin";
  WriteTruthFile(Small(), 3, path);
  const std::string why = Refusal(Small(R"(, "release": {"x_m": 2.0})"), path);
  EXPECT_NE(why.find(path), std::string::npos) << why;
  EXPECT_NE(why.find("field.release.x_m is 1.2 there, 2 in this scenario"), std::string::npos) << why;
  const std::string grid = Refusal(
      ParseScenarioJson(R"({"field": {"kind": "pde", "solver": "finite_difference", "nx": 43, "ny": 41}})", "t.json"),
      path);
  EXPECT_NE(grid.find("41 x 41 grid"), std::string::npos) << grid;
}

TEST_F(TruthFile, RefusesACutFileAndOneThatIsNotATruthFile) {
  const std::string path = dir_ + "/truth.bin";
  WriteTruthFile(Small(), 3, path);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 8);
  const std::string cut = Refusal(Small(), path);
  EXPECT_NE(cut.find("cut short"), std::string::npos) << cut;
  const std::string other = dir_ + "/other.bin";
  std::ofstream(other) << std::string(4096, 'x');
  const std::string foreign = Refusal(Small(), other);
  EXPECT_NE(foreign.find("not a coplan truth file"), std::string::npos) << foreign;
  std::ofstream(dir_ + "/short.bin") << "CPLTRUTH";
  EXPECT_NE(Refusal(Small(), dir_ + "/short.bin").find("shorter than a truth file's header"), std::string::npos);
  EXPECT_NE(Refusal(Small(), dir_ + "/missing.bin").find("cannot open"), std::string::npos);
}

// A launcher stopped (SIGINT) while it writes: the writing ends and nothing is left.
TEST_F(TruthFile, ACancelledWriteLeavesNothing) {
  const std::string path = dir_ + "/truth.bin";
  int asked = 0;
  EXPECT_THROW(WriteTruthFile(Small(), 5, path, [&] { return ++asked > 2; }), std::runtime_error);
  EXPECT_EQ(asked, 3);  // asked before each frame: cancelled before the third
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
  try {
    WriteTruthFile(Small(), 2, dir_ + "/no/such/truth.bin");
    FAIL() << "wrote into a directory that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create: No such file or directory"), std::string::npos) << e.what();
  }
}

TEST_F(TruthFile, OnlyASimulatedTruthIsShared) {
  const config::Scenario puff = ParseScenarioJson(R"({"field": {"kind": "puff"}})", "t.json");
  EXPECT_THROW(WriteTruthFile(puff, 3, dir_ + "/truth.bin"), ConfigError);
  WriteTruthFile(Small(), 3, dir_ + "/truth.bin");
  try {
    MakeFieldSource(puff, dir_ + "/truth.bin");
    FAIL() << "a puff truth took a truth file";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("field.kind is 'puff'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace coplan
