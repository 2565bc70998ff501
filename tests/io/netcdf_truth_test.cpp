// A NetCDF truth written here from the analytic puff (known D) is read back as field.kind =
// netcdf, and D is identified within the estimation-core tolerance.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ncDim.h>
#include <ncFile.h>
#include <ncVar.h>

#include <gtest/gtest.h>

#include "coplan/closed_loop.hpp"
#include "coplan/mission_config.hpp"

namespace coplan {
namespace {

constexpr double kD = 0.004;
constexpr double kDTol = 0.10;  // estimation-core tolerance (noisy default scenario)

std::string WritePuff(const std::string& dir, int steps) {
  namespace nc = netCDF;
  const std::string path = dir + "/puff_truth.nc";
  PuffOptions po;
  po.diffusivity_m2_s = kD;
  AnalyticPuff puff(po);  // defaults: 8000 ppm, sigma 0.25 m at (1.2, 2.1)
  const int n = 71;
  nc::NcFile f(path, nc::NcFile::replace, nc::NcFile::nc4);
  const nc::NcDim dt = f.addDim("time", static_cast<size_t>(steps)), dy = f.addDim("y", n), dx = f.addDim("x", n);
  nc::NcVar t = f.addVar("time", nc::ncDouble, dt), x = f.addVar("x", nc::ncDouble, dx),
            y = f.addVar("y", nc::ncDouble, dy);
  nc::NcVar z = f.addVar("co2", nc::ncFloat, {dt, dy, dx});
  z.putAtt("units", "ppm");
  std::vector<double> c(n);
  for (int i = 0; i < n; ++i) c[i] = 3.5 * i / (n - 1);
  x.putVar(c.data());
  y.putVar(c.data());
  std::vector<float> s(static_cast<size_t>(n) * n);
  for (int k = 0; k < steps; ++k) {
    t.putVar({static_cast<size_t>(k)}, static_cast<double>(k));
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) s[static_cast<size_t>(j) * n + i] = static_cast<float>(puff.Sample(c[i], c[j], k).z);
    z.putVar({static_cast<size_t>(k), 0, 0}, {1, static_cast<size_t>(n), static_cast<size_t>(n)}, s.data());
  }
  return path;
}

TEST(NetcdfTruth, AnalyticPuffIsReadBackAndDIdentified) {
  const std::string dir = ::testing::TempDir();
  const int steps = 400;
  const std::string nc = WritePuff(dir, steps + 1);  // times 0..steps s: the run's whole span
  const std::string scenario = dir + "/netcdf_truth.json";
  std::ofstream(scenario) << R"({"name": "netcdf_truth", "time": {"steps": )" << steps
                          << R"(}, "field": {"kind": "netcdf", "truth_known": true, "diffusivity_m2_s": 0.004,
                               "netcdf": {"path": "puff_truth.nc", "variable": "co2"}}})";
  const config::Scenario sc = LoadScenario(scenario, {});
  auto field = MakeFieldSource(sc);
  // Read back exactly at nodes and snapshot times (float storage: 1e-7 relative).
  PuffOptions po;
  po.diffusivity_m2_s = kD;
  AnalyticPuff puff(po);
  EXPECT_NEAR(field->Sample(1.2, 2.1, 30).z, puff.Sample(1.2, 2.1, 30).z, 1e-3);
  const LoopOptions lo = ToLoopOptions(sc);
  ClosedLoop loop(lo, field.get(), field.get());
  loop.Run([](const TraceRow&) {});
  const double D = loop.FusedTheta()(0);
  std::printf("D-hat from the NetCDF truth: %.6f (truth %.4f)\n", D, kD);
  EXPECT_LE(std::abs(D - kD) / kD, kDTol) << D;
}

// What a test changes in a small truth file before its values are written (attributes).
using Tweak = std::function<void(netCDF::NcVar& z, netCDF::NcVar& t, netCDF::NcVar& x, netCDF::NcVar& y)>;

// A small truth file: nt x n x n, coordinates with spacing h, values `value`, only the first
// `written` snapshots written (the rest left to the fill value); transposed: z(time, x, y).
std::string WriteSmall(const std::string& path, size_t nt, size_t n, double h, double value, size_t written,
                       netCDF::NcFile::FileFormat format = netCDF::NcFile::nc4, const Tweak& tweak = nullptr,
                       bool transposed = false) {
  namespace nc = netCDF;
  nc::NcFile f(path, nc::NcFile::replace, format);
  const nc::NcDim dt = f.addDim("time", nt), dy = f.addDim("y", n), dx = f.addDim("x", n);
  nc::NcVar t = f.addVar("time", nc::ncDouble, dt), x = f.addVar("x", nc::ncDouble, dx),
            y = f.addVar("y", nc::ncDouble, dy);
  nc::NcVar z =
      f.addVar("z", nc::ncDouble, transposed ? std::vector<nc::NcDim>{dt, dx, dy} : std::vector<nc::NcDim>{dt, dy, dx});
  if (tweak) tweak(z, t, x, y);
  std::vector<double> c(n), tt(nt);
  for (size_t i = 0; i < n; ++i) c[i] = h * static_cast<double>(i);
  for (size_t k = 0; k < nt; ++k) tt[k] = static_cast<double>(k);
  x.putVar(c.data());
  y.putVar(c.data());
  t.putVar(tt.data());
  const std::vector<double> s(n * n, value);
  for (size_t k = 0; k < written; ++k) z.putVar({k, 0, 0}, {1, n, n}, s.data());
  return path;
}

// The hardening issue's NetCDF cases: each is refused naming the file and variable.
TEST(NetcdfTruth, FillValuesHugeValuesSpacingsAndDeclaredSizesAreRefused) {
  const std::string dir = ::testing::TempDir();
  auto error = [&](const std::string& path) {  // a run of 3 steps of 1 s: the small files' times 0..3 s
    const config::Scenario sc = ParseScenarioJson(
        R"({"time": {"steps": 3}, "field": {"kind": "netcdf", "netcdf": {"path": ")" + path + R"("}}})", "t");
    try {
      MakeFieldSource(sc);
      return std::string();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(error(WriteSmall(dir + "/ok.nc", 4, 8, 0.5, 100.0, 4)), "");
  const std::string unwritten = error(WriteSmall(dir + "/fill.nc", 4, 8, 0.5, 100.0, 2));
  EXPECT_NE(unwritten.find("variable 'z': fill value"), std::string::npos) << unwritten;
  EXPECT_NE(unwritten.find("time index 2"), std::string::npos) << unwritten;
  const std::string huge = error(WriteSmall(dir + "/huge.nc", 4, 8, 0.5, 1e308, 4));
  EXPECT_NE(huge.find("beyond +-1e12"), std::string::npos) << huge;
  const std::string wide = error(WriteSmall(dir + "/wide.nc", 4, 8, 1e300, 1.0, 4));
  EXPECT_NE(wide.find("variable 'x': spacing"), std::string::npos) << wide;
  const std::string fine = error(WriteSmall(dir + "/fine.nc", 4, 8, 1e-300, 1.0, 4));
  EXPECT_NE(fine.find("variable 'x': spacing"), std::string::npos) << fine;
  // 2 x 9000 x 9000 declared, nothing written: a small file asking for 1.3 GB.
  const std::string big = WriteSmall(dir + "/big.nc", 2, 9000, 0.0001, 0.0, 0);
  const std::string e = error(big);
  EXPECT_NE(e.find("values: more than"), std::string::npos) << e;
  // A classic file cut to half its size: the library would read the missing part as zeros.
  const std::string classic = WriteSmall(dir + "/classic.nc", 4, 8, 0.5, 100.0, 4, netCDF::NcFile::classic);
  EXPECT_EQ(error(classic), "");
  std::filesystem::resize_file(classic, std::filesystem::file_size(classic) / 2);
  const std::string cut = error(classic);
  EXPECT_NE(cut.find("classic.nc: truncated"), std::string::npos) << cut;
  // A classic header claiming 2^31 - 1 dimensions in a small file (found by fuzz_netcdf: the
  // library sized its tables by such a claim, 3.5 GB): refused before the library opens it.
  const std::string lying = WriteSmall(dir + "/lying.nc", 4, 8, 0.5, 100.0, 4, netCDF::NcFile::classic);
  {
    std::fstream f(lying, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(12);  // magic (4), numrecs (4), NC_DIMENSION tag (4), then the dimension count
    const char count[4] = {0x7f, static_cast<char>(0xff), static_cast<char>(0xff), static_cast<char>(0xff)};
    f.write(count, 4);
  }
  const std::string claim = error(lying);
  EXPECT_NE(claim.find("lying.nc: not a readable NetCDF file: the header declares 2147483647 items"), std::string::npos)
      << claim;
  for (const char* f : {"ok", "fill", "huge", "wide", "fine", "big", "classic", "lying"})
    std::filesystem::remove(dir + "/" + f + ".nc");
}

// The hardening issue's second NetCDF cases: the file's meaning is read, not assumed. Dimension
// names and order, CF packing and valid_range, units, the grid covering the domain and the times
// covering the run; each refusal names the file, and the variable or the key.
TEST(NetcdfTruth, DimensionsPackingUnitsAndCoverageAreChecked) {
  namespace nc = netCDF;
  const std::string dir = ::testing::TempDir();
  auto load = [&](const std::string& path, int steps, double* z_at_centre) {
    const config::Scenario sc =
        ParseScenarioJson(R"({"time": {"steps": )" + std::to_string(steps) +
                              R"(}, "field": {"kind": "netcdf", "netcdf": {"path": ")" + path + R"("}}})",
                          "t");
    try {
      auto field = MakeFieldSource(sc);
      if (z_at_centre) *z_at_centre = field->Sample(1.75, 1.75, 1).z;
      return std::string();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
  };
  auto expect_refused = [&](const std::string& path, int steps, const std::string& want) {
    const std::string e = load(path, steps, nullptr);
    EXPECT_NE(e.find(want), std::string::npos) << path << ": " << e;
    std::filesystem::remove(path);
  };
  // z(time, x, y) on a square grid: the sizes match, the meaning does not.
  expect_refused(WriteSmall(dir + "/transposed.nc", 4, 8, 0.5, 1.0, 4, nc::NcFile::nc4, nullptr, true), 3,
                 "variable 'z': must have the dimensions of time, y and x, in this order; it has (time, x, y)");
  // CF packing honoured: stored 100 with scale 0.5 and offset 10 is 60.
  double z = 0;
  const std::string packed = WriteSmall(dir + "/packed.nc", 4, 8, 0.5, 100.0, 4, nc::NcFile::nc4,
                                        [](nc::NcVar& zv, nc::NcVar&, nc::NcVar&, nc::NcVar&) {
                                          zv.putAtt("scale_factor", nc::ncDouble, 0.5);
                                          zv.putAtt("add_offset", nc::ncDouble, 10.0);
                                        });
  EXPECT_EQ(load(packed, 3, &z), "");
  EXPECT_NEAR(z, 60.0, 1e-9);  // a constant field: the spline reproduces it to roundoff
  std::filesystem::remove(packed);
  // A stored value outside valid_range is missing data.
  expect_refused(WriteSmall(dir + "/range.nc", 4, 8, 0.5, 100.0, 4, nc::NcFile::nc4,
                            [](nc::NcVar& zv, nc::NcVar&, nc::NcVar&, nc::NcVar&) {
                              const double range[2] = {0.0, 50.0};
                              zv.putAtt("valid_range", nc::ncDouble, 2, range);
                            }),
                 3, "variable 'z': value 100 at time index 0 outside its valid_range [0, 50]");
  // Units: centimetres converted (0..350 cm is the 3.5 m domain), feet refused, hours converted.
  const std::string cm = WriteSmall(dir + "/cm.nc", 4, 8, 50, 7.0, 4, nc::NcFile::nc4,
                                    [](nc::NcVar&, nc::NcVar&, nc::NcVar& x, nc::NcVar& y) {
                                      x.putAtt("units", "cm");
                                      y.putAtt("units", "centimetres");
                                    });
  EXPECT_EQ(load(cm, 3, &z), "");
  EXPECT_NEAR(z, 7.0, 1e-9);
  std::filesystem::remove(cm);
  expect_refused(WriteSmall(dir + "/ft.nc", 4, 8, 0.5, 1.0, 4, nc::NcFile::nc4,
                            [](nc::NcVar&, nc::NcVar&, nc::NcVar& x, nc::NcVar&) { x.putAtt("units", "ft"); }),
                 3, "variable 'x': units 'ft': not a length unit");
  const std::string hours = WriteSmall(
      dir + "/hours.nc", 4, 8, 0.5, 1.0, 4, nc::NcFile::nc4,
      [](nc::NcVar&, nc::NcVar& t, nc::NcVar&, nc::NcVar&) { t.putAtt("units", "hours since 2026-01-01 00:00:00"); });
  EXPECT_EQ(load(hours, 3 * 3600, nullptr), "");  // 0..3 h covers 10800 steps of 1 s
  expect_refused(hours, 3 * 3600 + 1, "time.steps");
  // Times shorter than the run: refused naming time.steps, as a recording's are.
  expect_refused(WriteSmall(dir + "/short.nc", 4, 8, 0.5, 1.0, 4), 10,
                 "time.steps: 10 steps of 1 s run from 0 to 10 s");
  // A grid beside the domain: its nodes start 0.5 m in.
  expect_refused(
      WriteSmall(dir + "/beside.nc", 4, 8, 0.5, 1.0, 4, nc::NcFile::nc4,
                 [](nc::NcVar&, nc::NcVar&, nc::NcVar& x, nc::NcVar&) { x.putAtt("add_offset", nc::ncDouble, 0.5); }),
      3, "[0.5, 4] x [0, 3.5] m does not cover the domain [0, 3.5] x [0, 3.5] m");
  // A time axis declaring 2^21 values in a small file: refused before they are read.
  expect_refused(WriteSmall(dir + "/long.nc", size_t{1} << 21, 4, 1.0, 1.0, 0), 3,
                 "variable 'time': 2097152 values: more than the 1048576");
}

TEST(NetcdfTruth, BadFilesNameTheFileAndVariable) {
  const std::string dir = ::testing::TempDir();
  const std::string nc = WritePuff(dir, 5);
  config::Scenario sc = ParseScenarioJson(
      R"({"field": {"kind": "netcdf", "netcdf": {"path": ")" + nc + R"(", "variable": "nope"}}})", "t");
  try {
    MakeFieldSource(sc);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("variable 'nope': not found"), std::string::npos) << e.what();
  }
  sc = ParseScenarioJson(R"({"field": {"kind": "netcdf", "netcdf": {"path": "/nonexistent.nc"}}})", "t");
  EXPECT_THROW(MakeFieldSource(sc), ConfigError);
}

}  // namespace
}  // namespace coplan
