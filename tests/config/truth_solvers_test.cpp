// The two solvers of a pde truth (field.solver): the exact series is the limit the finite
// differences converge to, and on the shipped scenarios it differs from the default 141 x 141
// finite-difference truth by no more than that truth's own discretisation error.
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "coplan/field_config.hpp"
#include "coplan/mission_config.hpp"
#include "coplan/process.hpp"

namespace coplan {
namespace {

std::vector<double> Frame(const config::Scenario& s, const std::string& solver, int nx, double t) {
  config::Scenario c = s;
  c.mutable_field()->set_solver(solver);
  c.mutable_field()->set_nx(nx);
  c.mutable_field()->set_ny(nx);
  auto truth = MakeFieldSource(c);
  // 36 x 36 nodes (0.1 m on 3.5 m): nodes of the 71 and the 141 grids, read there, no interpolation.
  const GridGeometry g = GridGeometry::Spanning(s.domain().lx_m(), s.domain().ly_m(), 36, 36);
  std::vector<double> out;
  truth->SampleGrid(g, t, &out);
  return out;
}

double Rms(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / static_cast<double>(a.size()));
}

struct Case {
  const char* file;
  std::vector<std::string> sets;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.file << " with " << c.sets.size() << " --set"; }

class TruthSolvers : public ::testing::TestWithParam<Case> {};

TEST_P(TruthSolvers, TheExactTruthIsTheLimitOfTheFiniteDifferences) {
  const Case& c = GetParam();
  const config::Scenario s = LoadScenario(std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/" + c.file, c.sets);
  ASSERT_FALSE(FiniteDifferenceTruth(s)) << "auto solves the shipped pde truths exactly";
  for (double t : {60.0, 300.0}) {
    const std::vector<double> exact = Frame(s, "exact", 141, t);
    const std::vector<double> fd141 = Frame(s, "finite_difference", 141, t);
    const std::vector<double> fd71 = Frame(s, "finite_difference", 71, t);
    const double e141 = Rms(exact, fd141), e71 = Rms(exact, fd71), step = Rms(fd71, fd141);
    // Second order in h (space h^2, and time, whose explicit step goes as h^2): halving h divides
    // the error by 4; measured 3.2 to 4.1 here (the two error terms mix), kept in [3, 5.5].
    EXPECT_GT(e71 / e141, 3.0) << c.file << " t " << t << ": " << e71 << " / " << e141;
    EXPECT_LT(e71 / e141, 5.5) << c.file << " t " << t << ": " << e71 << " / " << e141;
    // The 141 grid's own error is at most fd71 - fd141 for any order >= 1 (Richardson): the exact
    // truth lies no farther from it, so it moves a score by less than the grid's error does.
    EXPECT_LT(e141, step) << c.file << " t " << t;
    std::cout << c.file << " t " << t << ": rms exact - fd141 " << e141 << ", exact - fd71 " << e71 << ", fd71 - fd141 "
              << step << " (field units)\n";
  }
}

const Case kCases[] = {{"default.json", {}},
                       {"advection.json", {}},
                       {"two_formations.json", {}},
                       {"advection.json",  // the leak of docs/RESULTS.md, starting at 20 s
                        {"field.release.amplitude=0", "field.source.rate_per_s=150", "field.source.x_m=2.6",
                         "field.source.y_m=0.9", "field.source.sigma_m=0.1", "field.source.t_start_s=20"}},
                       {"advection.json",  // a leak that stops and starts again, and a second (field.sources[])
                        {"field.release.amplitude=0", "field.source.rate_per_s=150", "field.source.x_m=2.6",
                         "field.source.y_m=0.9", "field.source.sigma_m=0.1", "field.source.t_start_s=20",
                         "field.source.t_end_s=150", "field.sources.0.rate_per_s=150", "field.sources.0.x_m=2.6",
                         "field.sources.0.y_m=0.9", "field.sources.0.sigma_m=0.1", "field.sources.0.t_start_s=250",
                         "field.sources.1.rate_per_s=80", "field.sources.1.x_m=1.0", "field.sources.1.y_m=2.5",
                         "field.sources.1.sigma_m=0.15", "field.sources.1.t_start_s=40"}}};

std::string CaseName(const ::testing::TestParamInfo<Case>& i) {
  static const char* names[] = {"default", "advection", "two_formations", "leak", "leaks_switching"};
  return names[i.index];
}

INSTANTIATE_TEST_SUITE_P(Shipped, TruthSolvers, ::testing::ValuesIn(kCases), CaseName);

// The bound a simulated sensor's readings keep (the node's inbound check uses it when no
// saturation is set): the release's peak, plus each source's rate times its time on in the run.
TEST(TruthSolvers, ASimulatedTruthBoundsItsReadings) {
  const std::string dir = std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/";
  EXPECT_DOUBLE_EQ(SimulatedReadingBound(LoadScenario(dir + "default.json", {})), 8000.0);
  EXPECT_DOUBLE_EQ(SimulatedReadingBound(LoadScenario(
                       dir + "default.json",
                       {"field.release.amplitude=0", "field.source.rate_per_s=150", "field.source.t_start_s=20",
                        "field.source.t_end_s=100", "field.sources.0.rate_per_s=10", "field.sources.0.t_start_s=500"})),
                   150.0 * 80 + 10.0 * 75);  // 575 steps of 1 s: the second on for 75 s
  EXPECT_EQ(SimulatedReadingBound(LoadScenario(dir + "default.json", {"agent.sensor=topic", "runtime.mode=realtime"})),
            0.0);  // a real one
}

TEST(TruthSolvers, AutoFallsBackAndExactRefusesNamingWhy) {
  const std::string sc = std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/default.json";
  // D = 0 has no series: auto takes the finite differences, exact is refused with the reason.
  EXPECT_TRUE(FiniteDifferenceTruth(LoadScenario(sc, {"field.diffusivity_m2_s=0"})));
  try {
    LoadScenario(sc, {"field.diffusivity_m2_s=0", "field.solver=exact"});
    ADD_FAILURE() << "an exact truth with D = 0 was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("field.solver"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("D > 0"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(FiniteDifferenceTruth(LoadScenario(sc, {"field.solver=finite_difference"})));
}

}  // namespace
}  // namespace coplan
