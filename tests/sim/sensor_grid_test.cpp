// The sensor-grid path end to end on ../shared/data/example_grid.csv (synthetic: an analytic
// advection-diffusion puff, D = 0.003 m^2/s, v = (0.002, -0.001) m/s, noise 12 ppm).
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "coplan/closed_loop.hpp"
#include "coplan/mission_config.hpp"
#include "coplan/sensor_grid_csv.hpp"

namespace coplan {
namespace {

const std::string kScenario = std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/sensor_grid.json";

bool DataPresent() { return std::ifstream(std::string(COPLAN_SOURCE_DIR) + "/../shared/data/example_grid.csv").good(); }

TEST(SensorGrid, IdentifiesDWithinAFactorOfTwoAndMapsTheReconstruction) {
  if (!DataPresent()) GTEST_SKIP() << "../shared/data is not beside the checkout";
  const config::Scenario sc = LoadScenario(kScenario, {});
  const LoopOptions lo = ToLoopOptions(sc);
  auto truth = MakeFieldSource(sc);
  ClosedLoop loop(lo, truth.get(), truth.get());
  double final_rel = 1;
  loop.Run([&](const TraceRow& r) { final_rel = r.rmse_rel; });
  const double D = loop.FusedTheta()(0);
  EXPECT_GT(D, 0.003 / 2);
  EXPECT_LT(D, 0.003 * 2);
  EXPECT_LE(final_rel, 0.6);  // the acceptance bound, against the reconstructed field
}

TEST(SensorGrid, ReconstructionIsCloseToTheAnalyticPuffInsideTheGrid) {
  if (!DataPresent()) GTEST_SKIP() << "../shared/data is not beside the checkout";
  const config::Scenario sc = LoadScenario(kScenario, {});
  auto field = MakeFieldSource(sc);
  // The file's truth, in the domain frame (offset 1.75 m) and on the scenario clock (t = 0 at the
  // first frame, 0.28 s of the recording).
  const double D = 0.003, t0 = 0.35 * 0.35 / (4 * D), t_first = 0.28;
  auto analytic = [&](double x, double y, double t) {
    const double tr = t + t_first;
    const double dx = x - 1.75 - (-0.35 + 0.002 * tr), dy = y - 1.75 - (0.25 - 0.001 * tr);
    return 8000.0 * (t0 / (tr + t0)) * std::exp(-(dx * dx + dy * dy) / (4 * D * (tr + t0)));
  };
  // RMS error over the sensors' disc (radius 1.6 m about the grid centre) relative to the RMS of
  // the truth there, at several times. Measured: 0.085 at 20 s (the young, narrow puff between
  // sensors), 0.04-0.06 later; bound 0.15 (the 12 ppm sensor noise alone is ~0.03 at 200 s).
  constexpr double kRelBound = 0.15;
  for (double t : {20.0, 60.0, 120.0, 200.0}) {
    double se = 0, sz = 0;
    for (double x = 0.15; x < 3.4; x += 0.05)
      for (double y = 0.15; y < 3.4; y += 0.05) {
        if (std::hypot(x - 1.75, y - 1.75) > 1.6) continue;
        const double a = analytic(x, y, t), r = field->Sample(x, y, t).z;
        se += (a - r) * (a - r);
        sz += a * a;
      }
    const double rel = std::sqrt(se / sz);
    std::printf("t = %.0f s: reconstruction RMS error / RMS truth = %.3f\n", t, rel);
    EXPECT_LT(rel, kRelBound) << "t = " << t;
  }
}

TEST(SensorGrid, BadRecordingsNameFileAndLine) {
  const std::string dir = ::testing::TempDir();
  auto expect = [&](const std::string& body, const std::string& needle) {
    const std::string f = dir + "/bad_grid.csv";
    std::ofstream(f) << body;
    config::SensorGrid cfg;
    cfg.set_csv(f);
    cfg.set_baseline_window_s(10);
    try {
      LoadSensorGrid(cfg);
      FAIL() << "accepted: " << body;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect("time,sensor_id,x_m,y_m,value_ppm\n", "missing column 'time_s'");
  // Found by fuzz_sensor_grid: a repeated header column made the cell check index past the row.
  expect("time_s,sensor_id,x_m,y_m,value_ppm,x_m\n0,0,0,0,1,0\n",
         "bad_grid.csv:1: column 'x_m' appears twice in the header");
  expect("time_s,sensor_id,x_m,y_m,value_ppm\n0,0,0,0,1\n0,1,1,0,abc\n", "bad_grid.csv:3: column value_ppm");
  expect("time_s,sensor_id,x_m,y_m,value_ppm\n1,0,0,0,1\n0,1,1,0,1\n", "bad_grid.csv:3: time_s goes backwards");
  expect("time_s,sensor_id,x_m,y_m,value_ppm\n0,0,0,0,1\n0,1,1,0,1\n1,0,0,0,1\n", "lacks sensor 1");
  // The hardening issue's cases: a decimal comma, values beyond any sensor, coincident sensors.
  expect("time_s,sensor_id,x_m,y_m,value_ppm\n0,0,0,0,563,5\n", "bad_grid.csv:2: expected 5 cells");
  expect("time_s,sensor_id,x_m,y_m,value_ppm\n0,0,0,0,1e200\n", "bad_grid.csv:2: value_ppm 1e200");
  expect("time_s,sensor_id,x_m,y_m,value_ppm\n0,0,0,0,1\n0,1,0,0,1\n0,2,1,1,1\n",
         "sensors 0 and 1 are at the same position");
  expect("time_s,sensor_id,x_m,y_m,value_ppm\n0,0,0,0,1\n0,1,1,0,1\n0,2,2,0,1\n1,0,0,0,1\n1,1,1,0,1\n1,2,2,0,1\n",
         "collinear");
}

TEST(SensorGrid, ByteOrderMarkIsReadAndDuplicateBaselinesAreRefused) {
  const std::string dir = ::testing::TempDir();
  const std::string grid = dir + "/bom_grid.csv", base = dir + "/bom_base.csv";
  std::ofstream(grid) << "\xEF\xBB\xBFtime_s,sensor_id,x_m,y_m,value_ppm\r\n0,0,0,0,5\r\n0,1,1,0,6\r\n0,2,0,1,7\r\n"
                         "1,0,0,0,5\r\n1,1,1,0,6\r\n1,2,0,1,7\r\n";
  config::SensorGrid cfg;
  cfg.set_csv(grid);
  cfg.set_baseline_csv(base);
  std::ofstream(base) << "sensor_id,baseline_ppm\n0,1\n1,1\n2,1\n";
  const SensorGridOptions o = LoadSensorGrid(cfg);  // BOM and CRLF read
  ASSERT_EQ(o.frames.size(), 2u);
  EXPECT_DOUBLE_EQ(o.frames[1].excess[2], 6.0);
  std::ofstream(base) << "sensor_id,baseline_ppm\n0,1\n1,1\n1,2\n2,1\n";
  try {
    LoadSensorGrid(cfg);
    FAIL() << "a duplicate baseline was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bom_base.csv:4: sensor 1 has a baseline already"), std::string::npos)
        << e.what();
  }
}

// The hardening issue's CSV geometry and range cases: a baseline beyond any sensor's range, and a
// recording placed far off the domain by its offset (1 km: a wrong offset, or another site's
// file), each refused naming the file (and line, or key).
TEST(SensorGrid, HugeBaselinesAndSensorsOffTheDomainAreRefused) {
  const std::string dir = ::testing::TempDir();
  const std::string grid = dir + "/geo_grid.csv", base = dir + "/geo_base.csv";
  std::ofstream(grid) << "time_s,sensor_id,x_m,y_m,value_ppm\n0,0,0,0,5\n0,1,1,0,6\n0,2,0,1,7\n"
                         "600,0,0,0,5\n600,1,1,0,6\n600,2,0,1,7\n";
  std::ofstream(base) << "sensor_id,baseline_ppm\n0,1\n1,1e300\n2,1\n";
  config::SensorGrid cfg;
  cfg.set_csv(grid);
  cfg.set_baseline_csv(base);
  try {
    LoadSensorGrid(cfg);
    FAIL() << "a baseline of 1e300 was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("geo_base.csv:3: baseline_ppm 1e300 is beyond any sensor's range"),
              std::string::npos)
        << e.what();
  }
  std::ofstream(base) << "sensor_id,baseline_ppm\n0,1\n1,1\n2,1\n";
  auto field = [&](double offset) {
    const config::Scenario sc =
        ParseScenarioJson(R"({"time": {"steps": 10}, "field": {"kind": "sensor_grid", "sensor_grid": {"csv": ")" +
                              grid + R"(", "baseline_csv": ")" + base + R"(", "offset_x_m": )" +
                              std::to_string(offset) + R"(, "offset_y_m": 1}}})",
                          "t");
    try {
      MakeFieldSource(sc);
      return std::string();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(field(1), "");  // the three sensors at (1, 1), (2, 1), (1, 2): inside
  const std::string off = field(1000);
  EXPECT_NE(off.find("field.sensor_grid.csv"), std::string::npos) << off;
  EXPECT_NE(off.find("a sensor at (1000, 1) m in the domain frame"), std::string::npos) << off;
}

}  // namespace
}  // namespace coplan
