// A lockstep run over DDS (coplan-launch: separate processes) reproduces coplan-sim's trace:
// every number within kTraceRelTol, on Fast DDS, on Cyclone, and mixed (agents on Cyclone).
#include <gtest/gtest.h>

#include "../run_test_util.hpp"

namespace {

using namespace coplan::testing;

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
