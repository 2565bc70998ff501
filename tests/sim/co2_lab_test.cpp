// The real CO2 recording (../shared/data/co2_lab/, 24 SenseAir K30 sensors, 212 s) as a truth:
// its reconstruction, its scoring and its cross-validation. The recording tests skip without
// ../shared; the input checks run on a small synthetic recording written here.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <gtest/gtest.h>

#include "coplan/closed_loop.hpp"
#include "coplan/mission_config.hpp"
#include "coplan/percentile.hpp"
#include "coplan/sensor_grid_csv.hpp"

namespace coplan {
namespace {

const std::string kScenario = std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/co2_lab.json";
bool DataPresent() {
  return std::ifstream(std::string(COPLAN_SOURCE_DIR) + "/../shared/data/co2_lab/co2_grid.csv").good();
}

// All 24 sensors, as the recording holds them, reconstructed as co2_lab.json says.
SensorGridOptions AllSensors() {
  auto cfg = LoadScenario(kScenario, {}).field().sensor_grid();
  cfg.clear_holdout();
  return LoadSensorGrid(cfg);
}

TEST(Co2Lab, ReconstructionIsNonNegativeAndBoundedByWhatTheSensorsSaw) {
  if (!DataPresent()) GTEST_SKIP() << "../shared/data is not beside the checkout";
  const SensorGridOptions o = AllSensors();
  SensorGridField field(o);
  double peak = 0;
  for (const auto& f : o.frames) peak = std::max(peak, *std::max_element(f.excess.begin(), f.excess.end()));
  double lo = INFINITY, hi = -INFINITY;
  for (size_t n = 0; n < o.frames.size(); n += 5) {
    const double frame_max = *std::max_element(o.frames[n].excess.begin(), o.frames[n].excess.end());
    for (double x = 0; x <= 3.5; x += 0.05)
      for (double y = 0; y <= 3.5; y += 0.05) {
        const double z = field.SampleFrame(n, x, y).z;
        EXPECT_LE(z, frame_max) << "frame " << n;
        lo = std::min(lo, z);
        // Between frames too (Hermite in time, then the clamp).
        const double zt = field.Sample(x, y, o.frames[n].t_s + 0.1).z;
        lo = std::min(lo, zt);
        hi = std::max(hi, zt);
      }
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, peak);
}

// Leave-one-out over sensors: each sensor predicted from the other 23, every frame. The empty map
// (zero excess everywhere) is the bar: a reconstruction worse than it is no truth.
// Measured: RMS 1014 ppm against 2015 for the empty map (0.50); per frame median 696 ppm, 90th
// percentile 2094 ppm. The recorded plume is narrower than the sensor spacing (8859 ppm at
// sensor 11 while sensor 20, 0.6 m away, reads 0): no interpolant of 24 points resolves it.
constexpr double kLooOverEmptyMax = 0.6;
TEST(Co2Lab, LeaveOneOutErrorIsHalfTheEmptyMaps) {
  if (!DataPresent()) GTEST_SKIP() << "../shared/data is not beside the checkout";
  const SensorGridOptions o = AllSensors();
  const auto err = LeaveOneOutErrors(o);
  double se = 0, sr = 0;
  std::vector<double> per_frame(o.frames.size(), 0.0);
  for (size_t s = 0; s < err.size(); ++s)
    for (size_t f = 0; f < o.frames.size(); ++f) {
      se += err[s][f] * err[s][f];
      sr += o.frames[f].excess[s] * o.frames[f].excess[s];
      per_frame[f] += err[s][f] * err[s][f] / static_cast<double>(err.size());
    }
  for (auto& v : per_frame) v = std::sqrt(v);
  const double n = static_cast<double>(err.size() * o.frames.size());
  const double loo = std::sqrt(se / n), empty = std::sqrt(sr / n);
  std::printf(
      "leave-one-out RMS %.0f ppm (empty map %.0f ppm, ratio %.2f); per frame: median %.0f, p90 %.0f, max %.0f ppm\n",
      loo, empty, loo / empty, Percentile(per_frame, 50), Percentile(per_frame, 90), Percentile(per_frame, 100));
  EXPECT_LT(loo, kLooOverEmptyMax * empty);
}

// co2_lab.json end to end with the paper's estimator (the reference; the scenario's own is the
// ensemble with release rows, below), scored inside the hull and at the 4 held-out sensors. What holds, measured
// (coplan-sim, seed 1):
//   D-hat 0.00047 +- 0.00018 m^2/s, within 21 % of its final value over the last third;
//   map at the held-out sensors 1511 ppm RMS over time, the static spline of the other 20
//   sensors 879 ppm, the empty map 2555 ppm (the map 41 % below the empty one);
//   relative RMSE inside the hull: time-averaged 1.18, final 1.68 (the issue asks 0.6 / 0.5:
//   not met; docs/RESULTS.md "The real recording").
constexpr double kHoldoutMapOverEmptyMax = 0.7;  // the issue: at least 30 % below the empty map
constexpr double kDSettleBand = 0.25;            // the paper's run: measured 0.21 (the issue asks 0.15: not met by it)
// One run of co2_lab.json (with overrides): D-hat and its std at the end, how far D-hat strays
// from its final value over the last third, the hull relative RMSE and the held-out RMSEs.
struct LabRun {
  double D = 0, sd = 0, settle = 0, mean_rel = 0, final_rel = 0, map = 0, spline = 0, empty = 0;
  int sensors = 0;
};

LabRun RunLab(const std::vector<std::string>& overrides) {
  const config::Scenario sc = LoadScenario(kScenario, overrides);
  EXPECT_EQ(ScoreMask(sc), "hull");
  const LoopOptions lo = ToLoopOptions(sc);
  auto truth = MakeFieldSource(sc);
  ClosedLoop loop(lo, truth.get(), truth.get());
  std::vector<double> d;
  LabRun out;
  double rel_sum = 0;
  loop.Run([&](const TraceRow& r) {
    d.push_back(r.theta[0]);
    rel_sum += r.rmse_rel;
    out.final_rel = r.rmse_rel;
  });
  ThetaMat cov;
  const ThetaVec th = loop.FusedTheta(&cov);
  out.D = th(0);
  out.sd = std::sqrt(cov(0, 0));
  out.mean_rel = rel_sum / static_cast<double>(d.size());
  const auto& h = loop.holdout();
  out.sensors = h.sensors;
  out.map = h.Rmse(h.se_map);
  out.spline = h.Rmse(h.se_spline);
  out.empty = h.Rmse(h.se_empty);
  for (size_t k = 2 * d.size() / 3; k < d.size(); ++k)
    out.settle = std::max(out.settle, std::abs(d[k] - out.D) / out.D);
  std::printf(
      "[ figures  ] D-hat %.5f +- %.5f (last third within %.0f %%); hull rel RMSE mean %.2f final %.2f; held-out RMSE "
      "map %.0f, spline %.0f, empty %.0f ppm\n",
      out.D, out.sd, 100 * out.settle, out.mean_rel, out.final_rel, out.map, out.spline, out.empty);
  return out;
}

TEST(Co2Lab, PaperPipelineRunsEndToEndAndBeatsTheEmptyMapAtHeldOutSensors) {
  if (!DataPresent()) GTEST_SKIP() << "../shared/data is not beside the checkout";
  const LabRun r = RunLab({"estimator.kind=paper"});
  EXPECT_TRUE(std::isfinite(r.D) && r.D > 0) << r.D;
  EXPECT_TRUE(std::isfinite(r.sd) && r.sd > 0) << r.sd;
  EXPECT_LT(r.settle, kDSettleBand);
  EXPECT_EQ(r.sensors, 4);
  EXPECT_LT(r.map, kHoldoutMapOverEmptyMax * r.empty);
  EXPECT_TRUE(std::isfinite(r.spline));
  EXPECT_TRUE(std::isfinite(r.final_rel));
}

// The scenario's own estimator: the ensemble with release rows (the lab's plume is a release of
// about a minute, not a puff at t = 0; its centre kept in the room), a walk on v (the room's air
// turns: the plume drifts east, then south), readings far from the forecast down-weighted, not
// refused, and the field's own model error (field_error_rel 0.05: mass nobody reads gains spread
// as it ages, so the info law goes to see it). Measured (coplan-sim, seed 1): D-hat 0.00273
// +- 0.00003, within 3 % of its final value over the last third; hull relative RMSE
// time-averaged 0.43, final 0.35 (the paper's 1.18 / 1.68); held-out map 61 % below the empty
// map. The real-time bounds, each on seed 1 and on the median of seeds 1..kSeeds (bench/co2_lab.py
// over 48 seeds it was not tuned on: 94 % of the seeds meet the time-averaged bound, 92 % the
// final one, 98 % the held-out one, every seed the settling; docs/BENCHMARKS.md).
constexpr double kMeanRelMax = 0.6, kFinalRelMax = 0.5;  // the issue: relative RMSE inside the hull
constexpr double kDSettleMax = 0.15;                     // the issue: +-15 % over the last third
constexpr double kOverPaper = 0.7;                       // and well below the paper's run (measured 0.36 and 0.21)
constexpr int kSeeds = 5;                                // seeds 1..5: medians 0.50 / 0.35 / 0.03, held-out 0.40
TEST(Co2Lab, EnsembleMeetsTheIssuesBoundsOnTheShippedSeedAndInMedianOverSeeds) {
  if (!DataPresent()) GTEST_SKIP() << "../shared/data is not beside the checkout";
  const LabRun ens = RunLab({}), paper = RunLab({"estimator.kind=paper"});
  EXPECT_TRUE(std::isfinite(ens.D) && ens.D > 0) << ens.D;
  EXPECT_TRUE(std::isfinite(ens.sd) && ens.sd > 0) << ens.sd;
  EXPECT_LT(ens.settle, kDSettleMax);
  EXPECT_EQ(ens.sensors, 4);
  EXPECT_LT(ens.map, kHoldoutMapOverEmptyMax * ens.empty);
  EXPECT_LT(ens.mean_rel, kMeanRelMax);
  EXPECT_LT(ens.final_rel, kFinalRelMax);
  EXPECT_LT(ens.mean_rel, kOverPaper * paper.mean_rel);
  EXPECT_LT(ens.final_rel, kOverPaper * paper.final_rel);
  std::vector<double> mean_rel, final_rel, settle, held;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const LabRun r = seed == 1 ? ens : RunLab({"seed=" + std::to_string(seed)});
    mean_rel.push_back(r.mean_rel);
    final_rel.push_back(r.final_rel);
    settle.push_back(r.settle);
    held.push_back(r.map / r.empty);
  }
  EXPECT_LT(Percentile(mean_rel, 50), kMeanRelMax);
  EXPECT_LT(Percentile(final_rel, 50), kFinalRelMax);
  EXPECT_LT(Percentile(settle, 50), kDSettleMax);
  EXPECT_LT(Percentile(held, 50), kHoldoutMapOverEmptyMax);
}

TEST(Co2Lab, TheReleaseModelSaysTheRecordingIsNotOneGaussianRelease) {
  // estimator.kind = source assumes one Gaussian release; the lab's CO2 does not look like one
  // (measured: chi^2 per reading about 500 on every fitted step). The fit check must say so:
  // every fitted step counted as a misfit, and the warning the shells print.
  if (!DataPresent()) GTEST_SKIP() << "../shared/data is not beside the checkout";
  const config::Scenario sc = LoadScenario(kScenario, {"estimator.kind=source"});
  const LoopOptions lo = ToLoopOptions(sc);
  auto truth = MakeFieldSource(sc);
  ClosedLoop loop(lo, truth.get(), truth.get());
  loop.Run([](const TraceRow&) {});
  ASSERT_NE(loop.source(), nullptr);
  const auto& st = loop.source()->status();
  EXPECT_GT(st.fits, 0);
  EXPECT_EQ(st.misfit_steps, st.fits);
  EXPECT_GT(st.chi2_per_reading, 10 * lo.source.misfit_chi2);
  EXPECT_NE(loop.source()->FitWarning().find("do not fit one Gaussian release"), std::string::npos);
}

// A synthetic recording of 8 sensors on a ring (written here: runs without ../shared).
class SyntheticRecording : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/coplan_holdout_" + std::to_string(::getpid());
    std::filesystem::create_directories(dir_);
    std::ofstream g(dir_ + "/grid.csv");
    g << "time_s,sensor_id,x_m,y_m,value_ppm\n";
    for (int k = 0; k <= 20; ++k)
      for (int s = 0; s < 8; ++s)
        g << k * 1.0 << ',' << s << ',' << std::cos(s * M_PI / 4) << ',' << std::sin(s * M_PI / 4) << ','
          << 400 + 100 * s + k << '\n';
    std::ofstream b(dir_ + "/base.csv");
    b << "sensor_id,baseline_ppm\n";
    for (int s = 0; s < 8; ++s) b << s << ",400\n";
    std::ofstream(dir_ + "/sc.json") << R"({"time": {"ts_s": 1.0, "steps": 20}, "field": {"kind": "sensor_grid",
      "sensor_grid": {"csv": "grid.csv", "baseline_csv": "base.csv"}}})";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  // The truth built with `sets`; "" when accepted, else the error.
  std::string Error(const std::vector<std::string>& sets) {
    try {
      MakeFieldSource(LoadScenario(dir_ + "/sc.json", sets));
      return "";
    } catch (const ConfigError& e) {
      return e.what();
    }
  }
  std::string dir_;
};

TEST_F(SyntheticRecording, BadHoldoutsAndARunPastTheRecordingNameTheKey) {
  EXPECT_EQ(Error({}), "");
  EXPECT_EQ(Error({"field.sensor_grid.holdout=0,4"}), "");
  auto expect = [&](const std::vector<std::string>& sets, const std::string& key, const std::string& why) {
    const std::string e = Error(sets);
    EXPECT_NE(e.find(key), std::string::npos) << e;
    EXPECT_NE(e.find(why), std::string::npos) << e;
  };
  expect({"field.sensor_grid.holdout=8"}, "field.sensor_grid.holdout", "sensor 8 is not in");
  expect({"field.sensor_grid.holdout=-1"}, "field.sensor_grid.holdout", "sensor -1 is not in");
  expect({"field.sensor_grid.holdout=2,2"}, "field.sensor_grid.holdout", "listed twice");
  expect({"field.sensor_grid.holdout=0,1,2"}, "field.sensor_grid.holdout", "5 of 8 sensors left");
  expect({"field.sensor_grid.holdout=0,1,2,3,4,5,6,7"}, "field.sensor_grid.holdout", "0 of 8 sensors left");
  expect({"time.steps=21"}, "time.steps", "the recording");
}

TEST_F(SyntheticRecording, HeldOutSensorsAreScoredAgainstTheirRecordedValues) {
  auto truth = MakeFieldSource(LoadScenario(dir_ + "/sc.json", {"field.sensor_grid.holdout=0,4"}));
  const auto h = truth->HeldOut(10.5);
  ASSERT_EQ(h.size(), 2u);
  // Sensor 0 reads 400 + k, sensor 4 400 + 400 + k: excess k and 400 + k, linear between frames.
  EXPECT_NEAR(h[0].recorded, 10.5, 1e-9);
  EXPECT_NEAR(h[1].recorded, 410.5, 1e-9);
  EXPECT_NEAR(h[0].x, 1.75 + 1.0, 1e-12);  // the default offset (1.75, 1.75) m into the domain
  EXPECT_NEAR(h[1].x, 1.75 - 1.0, 1e-12);
  // The hull of the other six sensors: the centre is in, a held-out sensor's position is not.
  EXPECT_TRUE(truth->Scored(1.75, 1.75));
  EXPECT_FALSE(truth->Scored(h[0].x, h[0].y));
  EXPECT_FALSE(truth->Scored(0.1, 0.1));
  auto all = MakeFieldSource(LoadScenario(dir_ + "/sc.json", {"score.mask=all"}));
  EXPECT_TRUE(all->Scored(0.1, 0.1));
}

}  // namespace
}  // namespace coplan
