// Multi-host rehearsal (deploy/multihost/multihost.sh): one network namespace per process, a
// private subnet that exists only inside them. Lockstep runs reproduce coplan-sim's trace on
// every vendor mix; a real-time run with 10 ms delay and 5 % loss on every agent link stays
// within 1.5x of the loss-free run; nothing is left behind, also when the harness is killed.
// Needs root (CI runs as root); skipped otherwise.
#include <chrono>
#include <set>
#include <signal.h>
#include <thread>
#include <unistd.h>

#include <gtest/gtest.h>

#include "../run_test_util.hpp"

namespace {

using namespace coplan::testing;

const std::string kHarness = std::string(COPLAN_SOURCE_DIR) + "/deploy/multihost/multihost.sh";
constexpr double kImpairedFactor = 1.5;  // the acceptance bound: impaired within 1.5x of loss-free

// Output of a command (stdout).
std::string Capture(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

// What the harness could leave in this namespace: named namespaces, links, processes.
struct HostState {
  std::string netns, links;
  bool coplan_running;
};
HostState ReadHostState() {
  return {Capture("ip netns list | grep '^cplmh' || true"), Capture("ip -o link show | awk -F': ' '{print $2}'"),
          Shell("pgrep -f '[c]oplan-.*--netns'") == 0};
}

class MultiHost : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "needs root: network namespaces and veth pairs";
    before_ = ReadHostState();
    ASSERT_TRUE(before_.netns.empty()) << "namespaces of an earlier run: " << before_.netns;
  }
  void TearDown() override {
    if (IsSkipped()) return;
    const HostState after = ReadHostState();
    EXPECT_EQ(after.netns, "") << "namespaces left behind";
    EXPECT_EQ(after.links, before_.links) << "links of this namespace changed";
    EXPECT_FALSE(after.coplan_running) << "a coplan process survived";
  }
  static std::string Dir(const std::string& name) { return ::testing::TempDir() + "/coplan_multihost_" + name; }
  HostState before_;
};

// coplan-sim's trace of default.json, the first `steps` steps (sets: further --set options).
std::string SimTrace(int steps, const std::string& sets = "") {
  const std::string dir =
      ::testing::TempDir() + "/coplan_multihost_sim" + std::to_string(steps) + (sets.empty() ? "" : "_sets");
  EXPECT_EQ(Shell(kBin + "coplan-sim --quiet --no-figures --config " + kScenarios + "default.json --out " + dir +
                  " --set time.steps=" + std::to_string(steps) + sets),
            0);
  return dir + "/trace.csv";
}
constexpr int kSteps = 575;          // default.json
constexpr int kImpairedSteps = 150;  // lockstep over lossy links: each loss costs a repair round trip

void ExpectIsolated(const std::string& out) {
  const auto mh = ReadJson(out + "/multihost.json");
  EXPECT_TRUE(mh.at("isolated").get<bool>());
  EXPECT_EQ(mh.at("hosts").get<int>(), 7);  // mapper, fusion, planner, 4 agents
}

class MultiHostLockstep : public MultiHost, public ::testing::WithParamInterface<std::string> {};

TEST_P(MultiHostLockstep, TraceEqualsCoplanSim) {
  const std::string out = Dir("lockstep_" + GetParam());
  ASSERT_EQ(
      Shell(kHarness + " --no-figures --config " + kScenarios + "default.json --out " + out + " --dds " + GetParam()),
      0);
  ExpectSameTrace(SimTrace(kSteps), out + "/trace.csv");
  ExpectIsolated(out);
}

INSTANTIATE_TEST_SUITE_P(Vendors, MultiHostLockstep, ::testing::Values("fast", "cyclone", "mixed"),
                         [](const auto& i) { return i.param; });

// Lossy links change nothing in lockstep: reliable delivery repairs every loss.
TEST_F(MultiHost, LockstepOverImpairedLinksStillEqualsCoplanSim) {
  const std::string out = Dir("lockstep_impaired");
  ASSERT_EQ(Shell(kHarness + " --no-figures --config " + kScenarios + "default.json --out " + out +
                  " --dds mixed --impair-agents 10/0.05 --set time.steps=" + std::to_string(kImpairedSteps)),
            0);
  ExpectSameTrace(SimTrace(kImpairedSteps), out + "/trace.csv");
  const auto ports = ReadJson(out + "/multihost.json").at("netsim").at("ports");
  EXPECT_GT(ports.at("p3").at("rx_dropped").get<long>(), 0) << "no loss was applied";
  EXPECT_EQ(ports.at("p0").at("rx_dropped").get<long>(), 0) << "the mapper's link is not impaired";
}

// Consensus messages are best effort: the agents' resending repairs every loss (Fast DDS between
// the agents, each consensus exchange over two impaired links).
constexpr int kConsensusImpairedSteps = 60;  // nine exchanges a step, ~0.3 s a step at 10 ms
TEST_F(MultiHost, ConsensusLockstepOverImpairedLinksStillEqualsCoplanSim) {
  const std::string out = Dir("consensus_impaired");
  const std::string sets = " --set fusion.mode=consensus --set fusion.graph=ring --set fusion.consensus_iterations=3";
  ASSERT_EQ(
      Shell(kHarness + " --no-figures --config " + kScenarios + "default.json --out " + out +
            " --dds fast --impair-agents 10/0.05 --set time.steps=" + std::to_string(kConsensusImpairedSteps) + sets),
      0);
  ExpectSameTrace(SimTrace(kConsensusImpairedSteps, sets), out + "/trace.csv");
  const auto ports = ReadJson(out + "/multihost.json").at("netsim").at("ports");
  long dropped = 0;
  for (const char* p : {"p2", "p3", "p4", "p5"}) dropped += ports.at(p).at("rx_dropped").get<long>();
  EXPECT_GT(dropped, 0) << "no loss was applied";
  EXPECT_EQ(ports.at("p0").at("rx_dropped").get<long>(), 0) << "the mapper's link is not impaired";
}

// The replicated ensemble across namespaces, lossy links: four hosts (the agents alone), every
// replica's trace equal to coplan-sim's central ensemble, and every step agreed.
constexpr int kReplicatedImpairedSteps = 100;
TEST_F(MultiHost, ReplicatedLockstepOverImpairedLinksEqualsTheCentralEnsemble) {
  const std::string out = Dir("replicated_impaired");
  ASSERT_EQ(Shell(kHarness + " --no-figures --config " + kScenarios + "default.json --out " + out +
                  " --dds mixed --impair-agents 10/0.05 --set estimator.kind=ensemble --set fusion.mode=consensus"
                  " --set time.steps=" +
                  std::to_string(kReplicatedImpairedSteps)),
            0);
  const std::string sim = SimTrace(kReplicatedImpairedSteps, " --set estimator.kind=ensemble");
  for (int id = 0; id < 4; ++id) {
    ExpectSameTrace(sim, out + "/agent_" + std::to_string(id) + "/trace.csv");
    const auto share = ReadJson(out + "/share_agent_" + std::to_string(id) + ".json");
    EXPECT_EQ(share["agreed_steps"], kReplicatedImpairedSteps) << "agent " << id;
  }
  const auto mh = ReadJson(out + "/multihost.json");
  EXPECT_EQ(mh.at("hosts").get<int>(), 4);  // the agents alone
  long dropped = 0;
  for (const auto& [port, counts] : mh.at("netsim").at("ports").items()) dropped += counts.at("rx_dropped").get<long>();
  EXPECT_GT(dropped, 0) << "no loss was applied";
}

TEST_F(MultiHost, RealtimeWithDelayAndLossOnAgentLinksStaysWithinOneAndAHalfOfLossFree) {
  const std::string clean = Dir("rt_clean"), lossy = Dir("rt_lossy");
  // Rate 10 (100 ms steps): at rate 20 the 10 ms link delay and the software switch's queueing
  // left the fusion's 17.5 ms deadline no room on this machine when slow (1312 of 2300 readings
  // missed in the lossy run, final_rel 0.21 against 0.13).
  // 300 steps (30 s a run; the whole mission took two minutes of CI): D-hat has settled by then.
  const std::string run = kHarness + " --no-figures --mode realtime --config " + kScenarios +
                          "default.json --dds fast --set runtime.rate=10 --set time.steps=300 --out ";
  ASSERT_EQ(Shell(run + clean), 0);
  ASSERT_EQ(Shell(run + lossy + " --impair-agents 10/0.05 --seed 7"), 0);
  const auto a = Summary(clean), b = Summary(lossy);
  const double d0 = a["theta"]["lap"]["estimate"], d1 = b["theta"]["lap"]["estimate"];
  const double r0 = a["rmse"]["final_rel"], r1 = b["rmse"]["final_rel"];
  EXPECT_GT(d1, d0 / kImpairedFactor);
  EXPECT_LT(d1, d0 * kImpairedFactor);
  EXPECT_LT(r1, r0 * kImpairedFactor);
  // The drops, as the run reports them: at the switch and as steps that went without.
  const auto ports = ReadJson(lossy + "/multihost.json").at("netsim").at("ports");
  long dropped = 0, frames = 0;
  for (const auto& p : {"p3", "p4", "p5", "p6"}) {
    dropped += ports.at(p).at("rx_dropped").get<long>() + ports.at(p).at("tx_dropped").get<long>();
    frames += ports.at(p).at("rx_frames").get<long>() + ports.at(p).at("tx_frames").get<long>() +
              ports.at(p).at("tx_dropped").get<long>();
  }
  std::cout << "[ figures  ] D " << d0 << " -> " << d1 << ", final_rel " << r0 << " -> " << r1 << "; agent-link frames "
            << frames << ", dropped " << dropped << "; missing readings " << b["missing_readings"]
            << ", missed waypoints " << b["agent_missed_waypoints"] << "\n";
  RecordProperty("dropped_frames", static_cast<int>(dropped));
  EXPECT_GT(dropped, 0);
  // 5 % loss per direction with Bernoulli draws over thousands of frames (sd of the rate under 0.3 %): within [3 %, 7
  // %].
  EXPECT_NEAR(static_cast<double>(dropped) / static_cast<double>(frames), 0.05, 0.02);
}

// The harness tears down on a signal too: killed while the run is going, it leaves nothing.
TEST_F(MultiHost, KilledHarnessLeavesNothingBehind) {
  const std::string out = Dir("killed");
  std::filesystem::remove_all(out);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = kHarness + " --no-figures --mode realtime --config " + kScenarios + "default.json --out " +
                            out + " > /dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait (bounded) until the run is under way: the hosts file is written after the namespaces.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!std::filesystem::exists(out + "/hosts.txt") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(std::filesystem::exists(out + "/hosts.txt"));
  while (Shell("pgrep -f '[c]oplan-agent.*--netns'") != 0 && Shell("pgrep -f '[c]oplan-launch.*--netns'") != 0 &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(pid, SIGTERM);
  int st = 0;
  ASSERT_EQ(waitpid(pid, &st, 0), pid);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) != 0) << "a killed run must not report success";
}

}  // namespace
