// Who may say what (the hardening issue): a flood of 10,000 admissible-looking readings, written
// while a lockstep mission runs, neither moves nor stops it, in plain mode and with an agent's own
// certificate, on both vendors. Each test process runs in its own network namespace
// (netns_run.sh), loopback only.
#include <chrono>
#include <filesystem>
#include <future>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "coplan/transport.hpp"

#include "../run_test_util.hpp"

namespace {

using namespace coplan::testing;
namespace fs = std::filesystem;

constexpr int kFlood = 10000;  // the flood
constexpr int kAgents = 4;     // default.json's formation

// 10,000 Measurements with valid agent ids, in-domain positions and plausible values, for steps
// far ahead of the mission (its last 400), written once the run is past step 30 by a participant
// made before the launch. Plain: one writer in each agent's partition (where the agents' readings
// travel, qos.hpp: without security anyone may write there), each reading its own agent's: refused
// as from the future. Secure: agent 0's own certificate, which may write in agent 0's partition
// only (a writer in agent 1's is refused by the vendor): its readings naming agents 1-3 are refused
// as not written by their agent (reason "writer"), its own as from the future. The run's trace
// equals the clean run's, it exits 0, and the mapper (the ensemble reads every reading) counts the
// refusals per reason. The flood's samples share four instances of a KEEP_LAST writer: the
// middleware may replace one not yet sent by the next, so the counts are at least one per reason,
// not 10,000.
class Flood : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

TEST_P(Flood, OfFutureAndForeignReadingsNeitherMovesNorStopsAMission) {
  const auto [dds, secure] = GetParam();
  const int steps = secure && dds == "fast" ? 1000 : 1500, first_rogue_step = steps - 400;
  const std::string tag = std::string("flood_") + dds + (secure ? "_secure" : "");
  const std::string sc = PrivateScenario("default", tag);
  const std::string base = ::testing::TempDir() + "/coplan_" + tag;
  const std::string pki = secure ? MakePki(sc, tag) : "";
  const std::string launch = kBin + "coplan-launch --no-figures --config " + sc + " --dds " + dds +
                             " --set estimator.kind=ensemble --set time.steps=" + std::to_string(steps) +
                             (secure ? " --security " + pki : "");
  ASSERT_EQ(Shell(launch + " --out " + base + "/clean"), 0);
  fs::remove_all(base + "/attacked");  // a trace of an earlier run would read as progress
  coplan::TransportOptions o;
  ASSERT_TRUE(coplan::ParseVendor(dds, &o.vendor));
  o.name = "rogue";
  if (secure) o.security = {pki, "coplan-agent-0"};
  coplan::Participant rp(o);
  std::vector<std::unique_ptr<coplan::Writer<coplan::wire::Measurement>>> rogues;
  if (secure) {
    EXPECT_THROW(rp.CreateWriter<coplan::wire::Measurement>({coplan::AgentPartition(1)}), coplan::TransportError)
        << "agent 0's identity may write in agent 1's partition";
    rogues.push_back(rp.CreateWriter<coplan::wire::Measurement>({coplan::AgentPartition(0)}));
  } else {
    for (int a = 0; a < kAgents; ++a)
      rogues.push_back(rp.CreateWriter<coplan::wire::Measurement>({coplan::AgentPartition(a)}));
  }
  auto attack = std::async(std::launch::async, [&]() -> std::pair<std::string, size_t> {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (ReadCsv(base + "/attacked/trace.csv").size() < 30 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // poll period of the trace's progress
    for (auto& w : rogues)                                         // the fusion and the mapper
      if (!w->WaitForMatched(2, std::chrono::seconds(20))) return {"a rogue writer matched no fusion and mapper", 0};
    const size_t rows = ReadCsv(base + "/attacked/trace.csv").size();
    for (int n = 0; n < kFlood; ++n) {
      coplan::wire::Measurement m;
      m.agent_id = n % kAgents;
      m.formation_id = 0;
      m.step = first_rogue_step + (n / kAgents) % (steps - first_rogue_step);
      m.x_m = 1 + 0.0001 * n, m.y_m = 1, m.value = 400, m.noise_std = 20, m.valid = true;
      rogues[secure ? 0 : static_cast<size_t>(m.agent_id)]->Write(m);
    }
    for (auto& w : rogues) w->WaitForAcks(std::chrono::seconds(10));
    return {"", rows};
  });
  std::string out;
  const int rc = ShellOut(launch + " --out " + base + "/attacked", &out);
  const auto [rogue_error, rows_then] = attack.get();
  ASSERT_EQ(rogue_error, "");
  ASSERT_LT(rows_then, static_cast<size_t>(first_rogue_step - coplan::kLockstepAhead))
      << "the flood went out after the run had reached its steps: not a test";
  ASSERT_EQ(rc, 0) << out;
  ExpectSameTrace(base + "/clean/trace.csv", base + "/attacked/trace.csv");
  const auto s = Summary(base + "/attacked");
  EXPECT_GE(s.value("refused_Measurement_future", 0.0), 1) << s.dump();
  if (secure) {
    EXPECT_GE(s.value("refused_Measurement_writer", 0.0), 1) << s.dump();
  }
  EXPECT_GE(s["fusion_refused_Measurement"].get<double>(), 1) << s.dump();
  EXPECT_EQ(s["fusion_conflicting_readings"].get<double>(), 0) << s.dump();
}

INSTANTIATE_TEST_SUITE_P(Modes, Flood, ::testing::Combine(::testing::Values("fast", "cyclone"), ::testing::Bool()),
                         [](const auto& i) {
                           return std::get<0>(i.param) + (std::get<1>(i.param) ? "_secure" : "_plain");
                         });

// Without security, a writer in agent 0's partition writing agent 1's reading is refused by every
// reader (reason "writer"): the partition a sample travels in must be its sender's.
TEST(SenderPartition, ASampleNamingAnotherSenderIsRefused) {
  coplan::TransportOptions o;
  o.name = "sender_partition";
  o.domain_id = 7;
  coplan::Participant pw(o), pr(o);
  coplan::InboundBounds b;
  b.agents = kAgents;
  b.formations = 1;
  b.steps = 100;
  pr.SetInbound(b);
  auto reader = pr.CreateReader<coplan::wire::Measurement>();
  auto own = pw.CreateWriter<coplan::wire::Measurement>({coplan::AgentPartition(0)});
  ASSERT_TRUE(own->WaitForMatched(1, std::chrono::seconds(10)));
  coplan::wire::Measurement m;
  m.agent_id = 1, m.step = 3, m.x_m = 1, m.y_m = 1, m.value = 1, m.noise_std = 1, m.valid = true;
  own->Write(m);  // agent 1's reading from agent 0's partition: refused
  m.agent_id = 0;
  own->Write(m);  // agent 0's own: taken (the positive control, and the order's marker)
  coplan::wire::Measurement got;
  ASSERT_TRUE(reader->Take(&got, std::chrono::seconds(10)));
  EXPECT_EQ(got.agent_id, 0);
  EXPECT_EQ(reader->refused(), 1);
  EXPECT_EQ(reader->refused_reasons()["writer"], 1);
  // Trusted to relay (a replica's reference): agent 0's writers may write agent 1's reading.
  pr.TrustRelaysFrom(0);
  m.agent_id = 1;
  own->Write(m);
  ASSERT_TRUE(reader->Take(&got, std::chrono::seconds(10)));
  EXPECT_EQ(got.agent_id, 1);
  EXPECT_EQ(reader->refused(), 1);
}

}  // namespace
