// coplan-sim as a user runs it: exit codes, outputs, determinism.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "coplan/run_outputs.hpp"

namespace {

const std::string kSim = std::string(COPLAN_BINARY_DIR) + "/bin/coplan-sim";
const std::string kScenarios = std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/";

int RunSim(const std::string& args, std::string* err = nullptr) {
  // One file per process: ctest runs the tests of this file in parallel processes.
  const std::string errfile = ::testing::TempDir() + "/coplan_cli_err_" + std::to_string(getpid()) + ".txt";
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
  EXPECT_EQ(RunSim("--config " + kScenarios + "default.json --out " + out +
                       " --set formations.0.offsets.0.x_m=0.3 --set time.stepz=1",
                   &err),
            2);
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
  ASSERT_EQ(
      RunSim("--config " + kScenarios + "advection.json --out " + a + " --set time.steps=60 --quiet --no-figures"), 0);
  ASSERT_EQ(
      RunSim("--config " + kScenarios + "advection.json --out " + b + " --set time.steps=60 --quiet --no-figures"), 0);
  const std::string ta = Slurp(a + "/trace.csv");
  EXPECT_EQ(ta, Slurp(b + "/trace.csv"));
  EXPECT_EQ(ta.substr(0, ta.find('\n')),
            "step,t_s,formation,center_x_m,center_y_m,z_hat,z_bar,error,rmse,rmse_rel,theta_lap,theta_z_x,theta_z_y");
  EXPECT_EQ(std::count(ta.begin(), ta.end(), '\n'), 61);
  const std::string s = Slurp(a + "/summary.json");
  for (const char* key : {"\"steps\": 60", "\"terms\"", "\"theta\"", "\"estimate\"", "\"std\"", "\"truth\"",
                          "\"initial\"", "\"final_rel\"", "\"wall_s\""})
    EXPECT_NE(s.find(key), std::string::npos) << key;
}

// The summary gives each theta-hat's standard deviation (robust to correlated rows), and the run
// warns about a term it did not tell from zero. Measured (seed 1): advection z_x 0.0021 +- 0.0034
// (warned), lap 0.0034 +- 0.0003 (not warned; z_y 0.0045 +- 0.0023 sits on the 2-std line, so it is
// not asserted); default lap 0.0041 +- 0.0003 (not warned).
TEST(CoplanSim, ReportsThetaStdAndWarnsAboutATermNotToldFromZero) {
  const std::string a = ::testing::TempDir() + "/coplan_std_adv", d = ::testing::TempDir() + "/coplan_std_def";
  std::string err;
  ASSERT_EQ(RunSim("--config " + kScenarios + "advection.json --out " + a + " --quiet --no-figures", &err), 0);
  EXPECT_NE(err.find("warning: theta z_x = "), std::string::npos) << err;
  EXPECT_EQ(err.find("theta lap"), std::string::npos) << err;
  const std::string s = Slurp(a + "/summary.json");
  for (const char* term : {"\"lap\": {", "\"z_x\": {", "\"z_y\": {"}) {
    const size_t at = s.find(term);
    ASSERT_NE(at, std::string::npos) << term;
    const size_t sd = s.find("\"std\": ", at);
    ASSERT_NE(sd, std::string::npos) << term;
    const double v = std::atof(s.c_str() + sd + 7);
    EXPECT_GT(v, 0.0) << term;
    EXPECT_LT(v, 0.01) << term;  // far below the prior's 1.0: the rows did inform every term
  }
  ASSERT_EQ(RunSim("--config " + kScenarios + "default.json --out " + d + " --quiet --no-figures", &err), 0);
  EXPECT_EQ(err.find("warning"), std::string::npos) << err;
}

}  // namespace

namespace {

// A score that is no number fails the run (after its outputs are written), never reads as 0: a
// recording of three sensors 2 cm apart has no map node (5 cm apart) inside its hull.
TEST(CoplanSim, AScoreThatIsNoNumberFailsTheRun) {
  const std::string dir = ::testing::TempDir() + "/coplan_cli_nan_score_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  {
    std::ofstream g(dir + "/grid.csv");
    g << "time_s,sensor_id,x_m,y_m,value_ppm\n";
    for (int k = 0; k <= 6; ++k)
      g << k << ",0,0.011,0.011,500\n" << k << ",1,0.031,0.011,600\n" << k << ",2,0.011,0.031,700\n";
    std::ofstream(dir + "/base.csv") << "sensor_id,baseline_ppm\n0,400\n1,400\n2,400\n";
    std::ofstream(dir + "/sc.json") << R"({"time": {"steps": 5}, "field": {"kind": "sensor_grid",
      "sensor_grid": {"csv": "grid.csv", "baseline_csv": "base.csv"}}})";
  }
  std::string err;
  EXPECT_EQ(RunSim("--no-figures --config " + dir + "/sc.json --out " + dir + "/out", &err), 1) << err;
  EXPECT_NE(err.find("score is not a number"), std::string::npos) << err;
  EXPECT_TRUE(std::filesystem::exists(dir + "/out/summary.json"));
  std::filesystem::remove_all(dir);
}

// A run stopped before its first step (a process failed at start-up) scored no map: its summary
// says null, not a perfect 0 (found with a robot mission whose agents could not open their K30).
TEST(Summary, ARunWithNoScoredStepHasNullMapErrors) {
  const std::string dir = ::testing::TempDir() + "/coplan_summary_unscored";
  coplan::RunSummary s;
  s.terms = {"lap"};
  coplan::WriteSummary(dir, s);
  std::ifstream in(dir + "/summary.json");
  std::stringstream text;
  text << in.rdbuf();
  for (const char* key : {"\"initial\": null", "\"final\": null", "\"final_rel\": null", "\"mean_rel\": null"})
    EXPECT_NE(text.str().find(key), std::string::npos) << key << " in " << text.str();
  std::filesystem::remove_all(dir);
}

// The summary never states nonsense without saying so: a theta-hat that is no number or beyond
// any physical field, a relative score beyond [0, 100], a figure that is no number; each is a
// flag naming the key ("sane": false), and a warning on stderr. A clean summary is "sane": true.
TEST(Summary, NonsenseIsFlaggedNamingTheKey) {
  const std::string dir = ::testing::TempDir() + "/coplan_summary_flags";
  coplan::RunSummary s;
  s.terms = {"lap", "z_x", "z_y"};
  s.theta_estimate = {2147483648.0, NAN, 0.001};
  s.theta_std = {1, 1, 1};
  s.rmse_initial = 1, s.rmse_final = 0.5, s.rmse_final_rel = 1e300, s.rmse_rel_mean = 0.3;
  s.extra = {{"missing_readings", NAN}, {"lost_agents", 0}};
  const std::vector<std::string> flags = coplan::SanityFlags(s);
  ASSERT_EQ(flags.size(), 4u) << ::testing::PrintToString(flags);
  EXPECT_EQ(flags[0], "theta.lap.estimate 2147483648: beyond +-1e3, no physical field");
  EXPECT_EQ(flags[1], "theta.z_x.estimate: no number (the identifier gave none)");
  EXPECT_EQ(flags[2], "rmse.final_rel 1.0000000000000001e+300: beyond the sanity range [0, 100]");
  EXPECT_EQ(flags[3], "missing_readings: no number");
  coplan::WriteSummary(dir, s);
  const std::string text = Slurp(dir + "/summary.json");
  EXPECT_NE(text.find("\"sane\": false"), std::string::npos) << text;
  EXPECT_NE(text.find("\"sanity_flags\""), std::string::npos) << text;
  s.theta_estimate = {-0.001, 0.001, 0.001};  // a negative D beyond 3 std (1e-4) left the model's range
  s.theta_std = {1e-4, 1, 1};
  s.rmse_final_rel = 0.2;
  s.extra = {{"lost_agents", 0}};
  ASSERT_EQ(coplan::SanityFlags(s).size(), 1u);
  EXPECT_EQ(coplan::SanityFlags(s)[0],
            "theta.lap.estimate -0.001: a negative diffusivity beyond 3 of its std, "
            "outside the model's range (D >= 0)");
  s.theta_std = {1e-3, 1, 1};  // within its noise of 0: an estimate, not nonsense
  EXPECT_TRUE(coplan::SanityFlags(s).empty());
  s.theta_estimate = {0.004, 0.001, 0.001};
  s.extra = {{"lost_agents", 0}};
  EXPECT_TRUE(coplan::SanityFlags(s).empty());
  coplan::WriteSummary(dir, s);
  EXPECT_NE(Slurp(dir + "/summary.json").find("\"sane\": true"), std::string::npos);
  std::filesystem::remove_all(dir);
  // End to end: the hardening issue's prior of 2147483648 used to be reported as D-hat 2.1e9, exit 0;
  // it is now outside the prior's range, refused before the run.
  const std::string out = ::testing::TempDir() + "/coplan_summary_prior";
  std::string err;
  ASSERT_EQ(RunSim("--config " + kScenarios + "default.json --out " + out +
                       " --quiet --no-figures --set time.steps=50 --set model.prior_mean=2147483648",
                   &err),
            2)
      << err;
  EXPECT_NE(err.find("model.prior_mean[0]: must be in [-1000, 1000]"), std::string::npos) << err;
  std::filesystem::remove_all(out);
}

// A final theta outside its prior's plausible range (kPlausibleSigmas prior sigmas) is said, in
// summary.json (theta_outside_prior, each term's prior_range) and on stderr; it is no sanity flag
// (the estimate may be right and the prior wrong). End to end: a paper-pipeline prior of D 0 +-
// 1e-4 (range +-5e-4) that the readings overrule (D-hat about 0.004 on default.json).
TEST(Summary, AnEstimateOutsideItsPriorsPlausibleRangeIsSaid) {
  coplan::RunSummary s;
  s.terms = {"lap"};
  s.theta_estimate = {0.5};
  s.theta_plausible = {{1e-5, 0.6}};
  EXPECT_TRUE(coplan::OutsidePrior(s).empty());
  s.theta_estimate = {1.0};
  ASSERT_EQ(coplan::OutsidePrior(s).size(), 1u);
  EXPECT_EQ(
      coplan::OutsidePrior(s)[0].rfind(
          "theta.lap.estimate 1: outside its prior's plausible range [1.0000000000000001e-05, 0.59999999999999998]", 0),
      0u)
      << coplan::OutsidePrior(s)[0];
  EXPECT_TRUE(coplan::SanityFlags(s).empty());
  const std::string out = ::testing::TempDir() + "/coplan_outside_prior";
  std::string err;
  ASSERT_EQ(RunSim("--config " + kScenarios + "default.json --out " + out +
                       " --quiet --no-figures --set model.prior_std=1e-4",
                   &err),
            0)
      << err;
  const auto j = nlohmann::json::parse(Slurp(out + "/summary.json"));
  const double d = j["theta"]["lap"]["estimate"].get<double>();
  ASSERT_GT(d, 5e-4) << "the readings did not overrule the prior: not a test";
  EXPECT_EQ(j["theta"]["lap"]["prior_range"], nlohmann::json::array({-5e-4, 5e-4})) << j.dump();
  ASSERT_TRUE(j.contains("theta_outside_prior")) << j.dump();
  EXPECT_NE(j["theta_outside_prior"][0].get<std::string>().find("theta.lap.estimate"), std::string::npos);
  EXPECT_NE(err.find("outside its prior's plausible range"), std::string::npos) << err;
  EXPECT_TRUE(j["sane"].get<bool>());
  std::filesystem::remove_all(out);
}

// A leak that starts at 60 s: the truth is at ambient before, so those steps have no relative
// score. They are left out and counted, the scores are those of the steps after, every number is
// finite, and the run exits 0 (once, such a run printed mean_rel 1.7e297).
TEST(Summary, StepsBeforeALeakStartsAreLeftOutOfTheRelativeScores) {
  const std::string out = ::testing::TempDir() + "/coplan_leak_late";
  std::string err;
  constexpr int kSteps = 120, kStartS = 60;
  ASSERT_EQ(RunSim("--config " + kScenarios + "default.json --out " + out +
                       " --quiet --no-figures --set time.steps=" + std::to_string(kSteps) +
                       " --set field.release.amplitude=0 --set field.source.rate_per_s=150"
                       " --set field.source.t_start_s=" +
                       std::to_string(kStartS),
                   &err),
            0)
      << err;
  const std::string summary = Slurp(out + "/summary.json");
  // Steps 0..60 have t <= t_start: no excess yet (the source emits from t_start on).
  const size_t at = summary.find("\"steps_empty_truth\": ");
  ASSERT_NE(at, std::string::npos) << summary;
  const int empty = std::stoi(summary.substr(at + 21));
  EXPECT_GE(empty, kStartS);
  EXPECT_LE(empty, kStartS + 1);
  for (const char* key : {"\"final_rel\": ", "\"mean_rel\": "}) {
    const size_t k = summary.find(key);
    ASSERT_NE(k, std::string::npos) << key;
    const double v = std::stod(summary.substr(k + std::string(key).size()));
    EXPECT_TRUE(std::isfinite(v) && v >= 0 && v < 10) << key << v;
  }
  EXPECT_NE(err.find("no excess over ambient in"), std::string::npos) << err;
  std::filesystem::remove_all(out);
}

// The final map's peak locates a leak (summary.json map_peak_x_m/y_m, every estimator); the
// ensemble also gives its members' peaks with their spread. The leak of docs/RESULTS.md at
// (2.6, 0.9) m: measured 0.05 m off with the paper's map, 0.11 m with the ensemble's; the bound,
// 0.3 m, is the issue's for one leak.
TEST(Summary, TheFinalMapsPeakLocatesALeak) {
  constexpr double kPlaceM = 0.3;
  for (const char* kind : {"paper", "ensemble"}) {
    const std::string out = ::testing::TempDir() + "/coplan_peak_" + kind;
    std::string err;
    ASSERT_EQ(RunSim("--config " + kScenarios + "default.json --out " + out + " --quiet --no-figures" +
                         " --set estimator.kind=" + kind +
                         " --set field.release.amplitude=0 --set field.source.rate_per_s=150"
                         " --set field.source.x_m=2.6 --set field.source.y_m=0.9",
                     &err),
              0)
        << err;
    const auto s = nlohmann::json::parse(Slurp(out + "/summary.json"));
    ASSERT_TRUE(s.contains("map_peak_x_m")) << s.dump();
    EXPECT_LT(std::hypot(s["map_peak_x_m"].get<double>() - 2.6, s["map_peak_y_m"].get<double>() - 0.9), kPlaceM)
        << kind << " " << s.dump();
    if (std::string(kind) == "ensemble") {
      ASSERT_TRUE(s.contains("ensemble_peak_x_std")) << s.dump();
      EXPECT_GT(s["ensemble_peak_x_std"].get<double>(), 0);
    }
    std::filesystem::remove_all(out);
  }
}

// A continuous leak with nothing but estimator.kind = ensemble (the ensemble's identifier): the
// leak at (2.6, 0.9) m of rate 150 ppm/s and width 0.1 m in advection.json's wind, D 0.003 m^2/s,
// v (0.0015, 0.001) m/s, noise 20 ppm, seed 11. Bounds: D within 10 %, |v err| within 30 % of |v|,
// the leak within 0.3 m, the final map within 0.3 of the truth's RMS, the run consistent (measured
// D -0.03 %, v 1.8 %, the leak 0.5 mm off, rate 150.6 +- 4.0, map 0.003); before the identifier
// this run ended D -88 % with a std of 2.5 %, and said nothing.
TEST(Summary, ALeakIsLocatedAndIdentifiedWithTheDefaults) {
  const std::string out = ::testing::TempDir() + "/coplan_leak_defaults";
  std::string err;
  ASSERT_EQ(RunSim("--config " + kScenarios + "advection.json --out " + out +
                       " --quiet --no-figures --set estimator.kind=ensemble --set field.release.amplitude=0"
                       " --set field.source.rate_per_s=150 --set field.source.x_m=2.6 --set field.source.y_m=0.9"
                       " --set field.source.sigma_m=0.1 --set field.diffusivity_m2_s=0.003 --set field.vx_m_s=0.0015"
                       " --set field.vy_m_s=0.001 --set sensor.noise_std=20 --set seed=11",
                   &err),
            0)
      << err;
  const auto s = nlohmann::json::parse(Slurp(out + "/summary.json"));
  const auto& th = s["theta"];
  EXPECT_NEAR(th["lap"]["estimate"].get<double>(), 0.003, 0.1 * 0.003) << s.dump();
  const double ex = -th["z_x"]["estimate"].get<double>() - 0.0015, ey = -th["z_y"]["estimate"].get<double>() - 0.001;
  EXPECT_LT(std::hypot(ex, ey), 0.3 * std::hypot(0.0015, 0.001)) << s.dump();
  EXPECT_EQ(s["identified"], "leak") << s.dump();
  EXPECT_LT(std::hypot(s["leak_x_m"].get<double>() - 2.6, s["leak_y_m"].get<double>() - 0.9), 0.3) << s.dump();
  EXPECT_GT(s["leak_x_std"].get<double>(), 0);
  EXPECT_NEAR(s["leak_rate_per_s"].get<double>(), 150, 0.25 * 150) << s.dump();
  EXPECT_LE(s["rmse"]["final_rel"].get<double>(), 0.3) << s.dump();
  EXPECT_TRUE(s["estimator_consistent"].get<bool>()) << s.dump();
  std::filesystem::remove_all(out);
}

// A theta that has not settled by the end is said (EnsembleEstimator::kSettleSteps): a leak that
// starts at 300 s of 575 moves the ensemble's D by hundreds of its std over the last 200 steps
// (measured 324); the puff of default.json moves it by well under one (the family: at most 1.7),
// and stays consistent.
TEST(Summary, AnEnsembleThetaThatHasNotSettledIsSaid) {
  const std::string late = ::testing::TempDir() + "/coplan_not_settled", puff = late + "_puff";
  std::string err;
  ASSERT_EQ(RunSim("--config " + kScenarios + "default.json --out " + late +
                       " --quiet --no-figures --set estimator.kind=ensemble --set field.release.amplitude=0"
                       " --set field.source.rate_per_s=150 --set field.source.x_m=2.6 --set field.source.y_m=0.9"
                       " --set field.source.t_start_s=300",
                   &err),
            0)
      << err;
  EXPECT_NE(err.find("theta lap has not settled"), std::string::npos) << err;
  const std::string s = Slurp(late + "/summary.json");
  EXPECT_NE(s.find("\"estimator_consistent\": false"), std::string::npos) << s;
  EXPECT_NE(s.find("has not settled"), std::string::npos) << s;
  ASSERT_EQ(RunSim("--config " + kScenarios + "default.json --out " + puff +
                       " --quiet --no-figures --set estimator.kind=ensemble",
                   &err),
            0)
      << err;
  EXPECT_EQ(err.find("has not settled"), std::string::npos) << err;
  EXPECT_NE(Slurp(puff + "/summary.json").find("\"estimator_consistent\": true"), std::string::npos);
  std::filesystem::remove_all(late);
  std::filesystem::remove_all(puff);
}

}  // namespace
