// A lockstep run over DDS (coplan-launch: separate processes) reproduces coplan-sim's trace:
// every number within kTraceRelTol, on Fast DDS, on Cyclone, and mixed (agents on Cyclone).
#include <gtest/gtest.h>

#include "../run_test_util.hpp"

namespace {

using namespace coplan::testing;

struct Case {
  std::string scenario, dds, sets = "", label = "";  // sets: extra --set options for both runs; label: names them
  std::string launch = "";                           // extra coplan-launch options
};
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.scenario << "/" << c.dds << (c.label.empty() ? "" : " " + c.label);
}

const std::string kConsensusRing3 =
    " --set fusion.mode=consensus --set fusion.graph=ring --set fusion.consensus_iterations=3";
// The ensemble estimator in the mapper, fed the agents' Measurements, with its info planner law.
const std::string kEnsemble = " --set estimator.kind=ensemble";
// The release model in the mapper, fed the agents' Measurements (mixed: both vendors in one run).
const std::string kSource = " --set estimator.kind=source";

class Equivalence : public ::testing::TestWithParam<Case> {};

TEST_P(Equivalence, LockstepTraceEqualsCoplanSim) {
  const Case c = GetParam();
  const std::string dir =
      ::testing::TempDir() + "/coplan_eq_" + c.scenario + "_" + c.dds + (c.label.empty() ? "" : "_" + c.label);
  ASSERT_EQ(Shell(kBin + "coplan-sim --quiet --no-figures --config " + kScenarios + c.scenario + ".json --out " + dir +
                  "/sim" + c.sets),
            0);
  ASSERT_EQ(Shell(kBin + "coplan-launch --no-figures --config " + kScenarios + c.scenario + ".json --out " + dir +
                  "/dds --dds " + c.dds + c.sets + c.launch),
            0);
  ExpectSameTrace(dir + "/sim/trace.csv", dir + "/dds/trace.csv");
  // The summaries' theta-hat and its std (the mapper fuses the formations' published covariances).
  const auto ts = Summary(dir + "/sim")["theta"], td = Summary(dir + "/dds")["theta"];
  for (const auto& [term, v] : ts.items())
    for (const char* key : {"estimate", "std"}) {
      ASSERT_TRUE(td[term][key].is_number()) << term << "." << key;
      const double u = v[key], w = td[term][key];
      EXPECT_LE(std::abs(u - w), kTraceRelTol * std::max(std::abs(u), std::abs(w)))
          << term << "." << key << " " << u << " vs " << w;
    }
}

INSTANTIATE_TEST_SUITE_P(
    AllVendors, Equivalence,
    ::testing::Values(
        Case{"default", "fast"}, Case{"default", "cyclone"}, Case{"default", "mixed"}, Case{"two_formations", "fast"},
        Case{"two_formations", "cyclone"}, Case{"two_formations", "mixed"},
        // consensus mode: the agents are the fusion (no coplan-fusion process);
        // in "fast" they talk Fast DDS to each other, in "mixed" Cyclone DDS.
        Case{"default", "fast", kConsensusRing3, "consensus"}, Case{"default", "cyclone", kConsensusRing3, "consensus"},
        Case{"default", "mixed", kConsensusRing3, "consensus"}, Case{"default", "fast", kEnsemble, "ensemble"},
        Case{"default", "cyclone", kEnsemble, "ensemble"}, Case{"default", "mixed", kEnsemble, "ensemble"},
        Case{"advection", "mixed", kEnsemble, "ensemble"}, Case{"advection", "mixed", kSource, "source"},
        // every process simulating the truth itself (as one container per process does);
        // the other cases share one simulation per mission (coplan-launch's default)
        Case{"default", "cyclone", "", "truth_each", " --truth each"},
        // the scaling discovery (Fast DDS: two discovery servers; Cyclone: unicast to the peers' indices)
        Case{"default", "fast", "", "discovery_server", " --discovery server"},
        Case{"default", "cyclone", "", "discovery_server", " --discovery server"},
        // Cyclone's topology (each process finds only those it exchanges data with): across
        // formations, and with consensus shares (which write to every planner)
        Case{"two_formations", "cyclone", "", "discovery_server", " --discovery server"},
        Case{"default", "cyclone", kConsensusRing3, "consensus_discovery_server", " --discovery server"},
        // ROS 2 naming (rt/coplan/..., coplan_msgs types, keyless): the same trace, bit for bit.
        Case{"default", "fast", "", "ros2_naming", " --naming ros2"},
        Case{"default", "cyclone", "", "ros2_naming", " --naming ros2"},
        Case{"two_formations", "mixed", "", "ros2_naming", " --naming ros2"},
        // 25 processes (4 formations of 4, one map), both vendors; 150 of its 575 steps
        Case{"team16", "mixed", " --set time.steps=150", "150_steps"}),
    [](const auto& i) {
      return i.param.scenario + "_" + i.param.dds + (i.param.label.empty() ? "" : "_" + i.param.label);
    });

// The replicated ensemble: no fusion, mapper or planner process; every agent carries the whole
// estimator and plans for itself. Each agent's replica (its trace, its theta-hat and std) equals
// coplan-sim's central ensemble on the same seed, and the run's outputs are the lowest agent's.
const std::string kReplicated = " --set estimator.kind=ensemble --set fusion.mode=consensus";

class Replicated : public ::testing::TestWithParam<Case> {};

// The data of map.nc's map, std and theta series (ncdump's text after "data:"), for comparing
// two runs' maps value for value (the headers name the program).
std::string MapData(const std::string& path) {
  std::string text;
  EXPECT_EQ(ShellOut("ncdump -v z_bar,z_std,theta " + path + " | awk 'f;/^data:/{f=1}'", &text), 0) << path;
  EXPECT_NE(text.find("z_bar ="), std::string::npos) << path << ": " << text.substr(0, 200);
  return text;
}

TEST_P(Replicated, EveryAgentsReplicaEqualsTheCentralEnsemble) {
  const Case c = GetParam();
  const std::string dir = ::testing::TempDir() + "/coplan_rep_" + c.scenario + "_" + c.dds + "_" + c.label;
  ASSERT_EQ(Shell(kBin + "coplan-sim --quiet --no-figures --config " + kScenarios + c.scenario + ".json --out " + dir +
                  "/sim" + kEnsemble + c.sets),
            0);
  ASSERT_EQ(Shell(kBin + "coplan-launch --no-figures --config " + kScenarios + c.scenario + ".json --out " + dir +
                  "/dds --dds " + c.dds + kReplicated + c.sets + c.launch),
            0);
  const nlohmann::json processes = ReadJson(dir + "/dds/processes.json");
  const auto ts = Summary(dir + "/sim")["theta"];
  const std::string sim_map = MapData(dir + "/sim/map.nc");
  int agents = 0;
  for (const auto& p : processes["processes"]) {
    if (p["role"] == "mapper" && !c.launch.empty()) continue;  // --recorder: its outputs are the run's (below)
    ASSERT_EQ(p["role"], "agent") << "a replicated mission runs its agents only: " << p.dump();
    const std::string id = std::to_string(p["index"].get<int>());
    ExpectSameTrace(dir + "/sim/trace.csv", dir + "/dds/agent_" + id + "/trace.csv");
    EXPECT_TRUE(MapData(dir + "/dds/agent_" + id + "/map.nc") == sim_map) << "agent " << id << "'s map.nc";
    const auto share = ReadJson(dir + "/dds/share_agent_" + id + ".json");
    EXPECT_EQ(share["missing_readings"], 0) << "agent " << id;
    for (const auto& [term, v] : ts.items()) {
      const double u = v["estimate"], w = share["theta"][term], su = v["std"], sw = share["theta_std"][term];
      EXPECT_LE(std::abs(u - w), kTraceRelTol * std::max(std::abs(u), std::abs(w))) << "agent " << id << " " << term;
      EXPECT_LE(std::abs(su - sw), kTraceRelTol * std::max(std::abs(su), std::abs(sw)))
          << "agent " << id << " " << term;
    }
    ++agents;
  }
  EXPECT_EQ(agents, Summary(dir + "/sim")["formations"].get<int>() == 4 ? 16 : 4);
  ExpectSameTrace(dir + "/sim/trace.csv", dir + "/dds/trace.csv");
}

INSTANTIATE_TEST_SUITE_P(AllVendors, Replicated,
                         ::testing::Values(Case{"default", "fast", "", "replicated"},
                                           Case{"default", "cyclone", "", "replicated"},
                                           Case{"advection", "mixed", "", "replicated"},
                                           // 16 replicas of 4 formations, both vendors; 150 of its 575 steps
                                           Case{"team16", "mixed", " --set time.steps=150", "replicated"}),
                         [](const auto& i) { return i.param.scenario + "_" + i.param.dds + "_" + i.param.label; });

}  // namespace
