// DIR/map.nc opens with the NetCDF library and carries CF-1.8 metadata, coordinates and series.
#include <cmath>
#include <cstdlib>
#include <ncDim.h>
#include <ncFile.h>
#include <ncGroupAtt.h>
#include <ncVar.h>
#include <ncVarAtt.h>

#include <gtest/gtest.h>

namespace {

namespace nc = netCDF;
const std::string kSim = std::string(COPLAN_BINARY_DIR) + "/bin/coplan-sim";
const std::string kScenarios = std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/";

std::string Att(const nc::NcVar& v, const std::string& name) {
  std::string s;
  v.getAtt(name).getValues(s);
  return s;
}

TEST(MapNc, HasCfDimensionsCoordinatesUnitsAndSeries) {
  const std::string out = ::testing::TempDir() + "/coplan_mapnc";
  ASSERT_EQ(std::system((kSim + " --quiet --no-figures --config " + kScenarios + "two_formations.json --out " + out +
                         " --set time.steps=60 --set output.snapshot_every=10")
                            .c_str()),
            0);
  nc::NcFile f(out + "/map.nc", nc::NcFile::read);
  std::string conv;
  f.getAtt("Conventions").getValues(conv);
  EXPECT_EQ(conv, "CF-1.8");
  EXPECT_EQ(f.getDim("x").getSize(), 71u);
  EXPECT_EQ(f.getDim("y").getSize(), 71u);
  EXPECT_EQ(f.getDim("time").getSize(), 7u);  // steps 0, 10, ..., 50 and the last (59)
  EXPECT_EQ(f.getDim("step").getSize(), 60u);
  EXPECT_EQ(f.getDim("formation").getSize(), 2u);
  EXPECT_EQ(f.getDim("agent").getSize(), 8u);
  const nc::NcVar x = f.getVar("x"), y = f.getVar("y"), t = f.getVar("time");
  EXPECT_EQ(Att(x, "units"), "m");
  EXPECT_EQ(Att(x, "axis"), "X");
  EXPECT_EQ(Att(y, "standard_name"), "projection_y_coordinate");
  EXPECT_EQ(Att(t, "units"), "s");
  std::vector<double> xs(71), ts(7);
  x.getVar(xs.data());
  t.getVar(ts.data());
  EXPECT_DOUBLE_EQ(xs.front(), 0.0);
  EXPECT_NEAR(xs.back(), 3.5, 1e-12);
  EXPECT_NEAR(xs[1] - xs[0], 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(ts[1], 10.0);
  EXPECT_DOUBLE_EQ(ts[6], 59.0);
  for (const char* v : {"z_bar", "z_true", "z_error"}) {
    const nc::NcVar z = f.getVar(v);
    ASSERT_FALSE(z.isNull()) << v;
    EXPECT_EQ(z.getDimCount(), 3);
    EXPECT_EQ(z.getDim(0).getName(), "time");
    EXPECT_EQ(z.getDim(1).getName(), "y");
    EXPECT_EQ(z.getDim(2).getName(), "x");
    EXPECT_EQ(Att(z, "units"), "ppm");
    EXPECT_FALSE(Att(z, "long_name").empty());
  }
  // Truth at t = 0 is the release: 8000 ppm peak near (1.2, 2.1); the map starts empty.
  std::vector<float> z0(71 * 71), m0(71 * 71);
  f.getVar("z_true").getVar({0, 0, 0}, {1, 71, 71}, z0.data());
  f.getVar("z_bar").getVar({0, 0, 0}, {1, 71, 71}, m0.data());
  EXPECT_NEAR(z0[42 * 71 + 24], 8000.0, 1.0);
  for (float v : m0) EXPECT_EQ(v, 0.0f);
  // Series: centres start at the configured positions; theta carries its truth.
  std::vector<double> cx(2);
  f.getVar("center_x").getVar({0, 0}, {1, 2}, cx.data());
  EXPECT_NEAR(cx[0], 0.8, 1e-12);
  EXPECT_NEAR(cx[1], 2.6, 1e-12);
  double truth = 0;
  f.getVar("theta").getAtt("truth").getValues(&truth);
  EXPECT_DOUBLE_EQ(truth, 0.004);
  EXPECT_EQ(Att(f.getVar("theta"), "term_names"), "lap");
}

}  // namespace

namespace {

// With the ensemble estimator, map.nc carries z_std(time, y, x): finite, non-negative, and it
// shrinks where the formation has measured (the spread at the end is below the one at the start).
TEST(MapNc, EnsembleWritesItsStdMap) {
  const std::string out = ::testing::TempDir() + "/coplan_mapnc_ens";
  ASSERT_EQ(std::system((kSim + " --quiet --no-figures --config " + kScenarios + "default.json --out " + out +
                         " --set time.steps=120 --set output.snapshot_every=20 --set estimator.kind=ensemble")
                            .c_str()),
            0);
  nc::NcFile f(out + "/map.nc", nc::NcFile::read);
  const nc::NcVar v = f.getVar("z_std");
  ASSERT_FALSE(v.isNull());
  EXPECT_EQ(Att(v, "units"), "ppm");
  const size_t n = f.getDim("time").getSize(), cells = 71 * 71;
  ASSERT_EQ(n, 7u);  // steps 0, 20, ..., 100 and the last (119)
  std::vector<float> s(n * cells);
  v.getVar(s.data());
  double first = 0, last = 0;
  for (size_t c = 0; c < cells; ++c) {
    ASSERT_TRUE(std::isfinite(s[c]) && s[c] >= 0) << c;
    first += s[c];
    last += s[(n - 1) * cells + c];
  }
  EXPECT_LT(last, first);
  // The paper's observer has no std: no z_std variable.
  ASSERT_EQ(std::system((kSim + " --quiet --no-figures --config " + kScenarios + "default.json --out " + out +
                         "_paper" + " --set time.steps=10")
                            .c_str()),
            0);
  nc::NcFile p(out + "_paper/map.nc", nc::NcFile::read);
  EXPECT_TRUE(p.getVar("z_std").isNull());
}

}  // namespace
