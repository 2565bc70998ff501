// A lockstep run over DDS (coplan-launch: separate processes) reproduces coplan-sim's trace:
// every number within kRelTol, on Fast DDS, on Cyclone, and mixed (agents on Cyclone).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace {

const std::string kBin = std::string(COPLAN_BINARY_DIR) + "/bin/";
const std::string kScenarios = std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/";
constexpr double kRelTol = 1e-9;  // the rule; the runs are in fact bit-identical

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

void ExpectSameTrace(const std::string& a, const std::string& b) {
  const auto x = ReadCsv(a), y = ReadCsv(b);
  ASSERT_GT(x.size(), 1u) << a;
  ASSERT_EQ(x.size(), y.size()) << "row count differs";
  ASSERT_EQ(x[0], y[0]) << "header differs";
  for (size_t r = 1; r < x.size(); ++r) {
    ASSERT_EQ(x[r].size(), y[r].size()) << "row " << r;
    for (size_t c = 0; c < x[r].size(); ++c) {
      const double u = std::stod(x[r][c]), v = std::stod(y[r][c]);
      ASSERT_LE(std::abs(u - v), kRelTol * std::max(1.0, std::max(std::abs(u), std::abs(v))))
          << "row " << r << " column " << x[0][c] << ": " << x[r][c] << " vs " << y[r][c];
    }
  }
}

int Shell(const std::string& cmd) {
  const int rc = std::system((cmd + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

struct Case {
  std::string scenario, dds;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.scenario << "/" << c.dds; }

class Equivalence : public ::testing::TestWithParam<Case> {};

TEST_P(Equivalence, LockstepTraceEqualsCoplanSim) {
  const Case c = GetParam();
  const std::string dir = ::testing::TempDir() + "/coplan_eq_" + c.scenario + "_" + c.dds;
  ASSERT_EQ(Shell(kBin + "coplan-sim --quiet --no-figures --config " + kScenarios + c.scenario + ".json --out " + dir + "/sim"), 0);
  ASSERT_EQ(Shell(kBin + "coplan-launch --no-figures --config " + kScenarios + c.scenario + ".json --out " + dir + "/dds --dds " + c.dds), 0);
  ExpectSameTrace(dir + "/sim/trace.csv", dir + "/dds/trace.csv");
}

INSTANTIATE_TEST_SUITE_P(AllVendors, Equivalence,
                         ::testing::Values(Case{"default", "fast"}, Case{"default", "cyclone"}, Case{"default", "mixed"},
                                           Case{"two_formations", "fast"}, Case{"two_formations", "cyclone"},
                                           Case{"two_formations", "mixed"}),
                         [](const auto& i) { return i.param.scenario + "_" + i.param.dds; });

}  // namespace
