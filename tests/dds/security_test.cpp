// DDS Security (issue: secure missions): a mission's PKI (deploy/security/make-pki.sh), secure
// lockstep runs equal to plain ones, outsiders and wrong roles shut out, no payload readable on
// the wire, bad material refused naming the file. Each test process runs in its own network
// namespace (netns_run.sh), loopback only.
#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <iterator>
#include <limits>
#include <sstream>
#include <thread>
#include <unistd.h>

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <nlohmann/json.hpp>
#include <sys/socket.h>

#include "coplan/transport.hpp"

#include "../run_test_util.hpp"

namespace {

using namespace coplan::testing;
namespace fs = std::filesystem;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

const std::string kSteps = " --set time.steps=40";

class SecureRun : public ::testing::TestWithParam<std::string> {};

// A secure lockstep run gives the plain run's trace (1e-9 rule), while an outsider without a
// certificate publishes rogue Waypoints and Measurements and tries to read, and a process with
// an agent's identity tries to publish a Waypoint: neither changes anything. The material is made
// for two formations (default.json's processes are formation 0's): formation 1's planner may
// address its own agents only.
TEST_P(SecureRun, EqualsThePlainRunAndShutsOutOutsidersAndWrongRoles) {
  const std::string dds = GetParam();
  const std::string tag = "secure_" + dds;
  const std::string sc = PrivateScenario("default", tag);
  const std::string pki = MakePki(PrivateScenario("two_formations", tag + "_pki"), tag);
  const std::string base = ::testing::TempDir() + "/coplan_" + tag;
  const std::string launch = kBin + "coplan-launch --no-figures --config " + sc + " --dds " + dds + kSteps;
  ASSERT_EQ(Shell(launch + " --out " + base + "/plain"), 0);

  std::atomic<bool> done{false};
  // The outsider: rogue samples on real agent ids, every 50 ms, for the whole secure run.
  auto outsider = std::async(std::launch::async, [&] {
    int sent = 0;
    while (!done) {
      Shell(kBin + "coplan-topic pub --dds " + dds +
            R"( Waypoint '{"agent_id": 0, "step": 5, "x_m": 3.4, "y_m": 3.4, "max_speed_m_s": 1}' --wait-readers 0)");
      Shell(
          kBin + "coplan-topic pub --dds " + dds +
          R"( Measurement '{"agent_id": 1, "step": 5, "x_m": 1, "y_m": 1, "value": 1e6, "noise_std": 20, "valid": true}' --wait-readers 1 --timeout 2)");  // matched to the eavesdropper
      ++sent;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return sent;
  });
  auto eavesdropper = std::async(std::launch::async, [&] {
    std::string out;
    ShellOut(kBin + "coplan-topic echo Measurement --timeout 8 --dds " + dds, &out);
    // What it heard beyond the outsider's own rogue readings (value 1e6): the mission's.
    std::istringstream lines(out);
    std::string heard;
    for (std::string line; std::getline(lines, line);)
      if (line.find("\"agent_id\"") != std::string::npos && line.find("\"value\":1000000.0") == std::string::npos)
        heard += line + "\n";
    // Positive control: it was listening (it heard the outsider's own rogue readings).
    const bool listening = out.find("\"value\":1000000.0") != std::string::npos;
    return std::make_pair(listening, heard);
  });
  std::string wrong_role;
  const int wrong_rc = ShellOut(
      kBin + "coplan-topic pub --dds " + dds + " --security " + pki + " --identity coplan-agent-0" +
          R"( Waypoint '{"agent_id": 1, "step": 3, "x_m": 3.4, "y_m": 3.4, "max_speed_m_s": 1}' --wait-readers 0)",
      &wrong_role);
  std::string wrong_params;
  const int wrong_params_rc = ShellOut(
      kBin + "coplan-topic pub --dds " + dds + " --security " + pki + " --identity coplan-agent-0" +
          R"( Parameters '{"formation_id": 0, "step": 3, "terms": "lap", "theta": [1], "cov": [1]}' --wait-readers 0)",
      &wrong_params);
  // Formation 1's planner: refused in formation 0's Waypoint partition; its own is granted
  // (the positive control: the identity itself works).
  const std::string as_planner1 =
      kBin + "coplan-topic pub --dds " + dds + " --security " + pki + " --identity coplan-planner-1";
  std::string other_formation, own_formation;
  const int other_rc = ShellOut(
      as_planner1 +
          R"( Waypoint '{"agent_id": 0, "formation_id": 0, "step": 3, "x_m": 3.4, "y_m": 3.4, "max_speed_m_s": 1}' --wait-readers 0)",
      &other_formation);
  const int own_rc = ShellOut(
      as_planner1 +
          R"( Waypoint '{"agent_id": 4, "formation_id": 1, "step": 3, "x_m": 3.4, "y_m": 3.4, "max_speed_m_s": 1}' --wait-readers 0)",
      &own_formation);
  // An agent's identity steers its own robot only (MotionGoal in its agent's partition, qos.hpp):
  // agent 0's goal for agent 1's robot is refused, its own granted (the positive control).
  const std::string as_agent0 =
      kBin + "coplan-topic pub --dds " + dds + " --security " + pki + " --identity coplan-agent-0";
  std::string other_robot, own_robot;
  const int other_robot_rc = ShellOut(
      as_agent0 +
          R"( MotionGoal '{"agent_id": 1, "step": 3, "x_m": 3.4, "y_m": 3.4, "speed_limit_m_s": 1}' --wait-readers 0)",
      &other_robot);
  const int own_robot_rc = ShellOut(
      as_agent0 +
          R"( MotionGoal '{"agent_id": 0, "step": 3, "x_m": 1, "y_m": 1, "speed_limit_m_s": 0.05}' --wait-readers 0)",
      &own_robot);
  // An agent's identity writes its own readings only (Measurement in its agent's partition,
  // qos.hpp): agent 0's reading for agent 1 is refused by the vendor, its own granted.
  std::string other_reading, own_reading;
  const int other_reading_rc = ShellOut(
      as_agent0 +
          R"( Measurement '{"agent_id": 1, "step": 3, "x_m": 1, "y_m": 1, "value": 1, "noise_std": 20, "valid": true}' --wait-readers 0)",
      &other_reading);
  const int own_reading_rc = ShellOut(
      as_agent0 +
          R"( Measurement '{"agent_id": 0, "step": 0, "x_m": 1, "y_m": 1, "value": 1, "noise_std": 20, "valid": true}' --wait-readers 0)",
      &own_reading);
  std::string out;
  const int rc = ShellOut(launch + " --security " + pki + " --out " + base + "/secure", &out);
  done = true;
  const int sent = outsider.get();
  const auto eaves = eavesdropper.get();
  ASSERT_EQ(rc, 0) << out;
  EXPECT_EQ(out.find("DDS Security is off"), std::string::npos) << out;
  ExpectSameTrace(base + "/plain/trace.csv", base + "/secure/trace.csv");
  EXPECT_GT(sent, 0);
  EXPECT_TRUE(eaves.first) << "the eavesdropper heard nothing at all: not a test of the secure mission";
  EXPECT_EQ(eaves.second, "") << "an outsider read a secure mission's Measurements";
  EXPECT_NE(wrong_rc, 0) << "an agent's identity published a Waypoint: " << wrong_role;
  EXPECT_NE(wrong_role.find("Waypoint"), std::string::npos) << wrong_role;
  EXPECT_NE(wrong_params_rc, 0) << "an agent's identity published Parameters: " << wrong_params;
  EXPECT_NE(wrong_params.find("Parameters"), std::string::npos) << wrong_params;
  EXPECT_NE(other_rc, 0) << "formation 1's planner published in formation 0's partition: " << other_formation;
  EXPECT_NE(other_formation.find("partition coplan.formation.0"), std::string::npos) << other_formation;
  EXPECT_EQ(own_rc, 0) << "formation 1's planner could not publish to its own agents: " << own_formation;
  EXPECT_NE(other_robot_rc, 0) << "agent 0's identity steered agent 1's robot: " << other_robot;
  EXPECT_NE(other_robot.find("partition coplan.agent.1"), std::string::npos) << other_robot;
  EXPECT_EQ(own_robot_rc, 0) << "agent 0's identity could not steer its own robot: " << own_robot;
  EXPECT_NE(other_reading_rc, 0) << "agent 0's identity wrote agent 1's reading: " << other_reading;
  EXPECT_NE(other_reading.find("partition coplan.agent.1"), std::string::npos) << other_reading;
  EXPECT_EQ(own_reading_rc, 0) << "agent 0's identity could not write its own reading: " << own_reading;
}

INSTANTIATE_TEST_SUITE_P(Vendors, SecureRun, ::testing::Values("fast", "cyclone"),
                         [](const auto& i) { return i.param; });

// Without security: rogue samples beyond any mission's bounds (a waypoint 40 m outside the
// domain, theta = 1e300, an estimate centred 100 m away) are refused on reception and counted in
// summary.json, and the run's trace is the clean run's.
// The replicated ensemble under DDS Security (make-pki.sh --consensus grants the agents every
// agent's readings, the replica digests and histories): the secure lockstep run's every replica
// equals the plain run's, on each vendor.
class SecureReplicated : public ::testing::TestWithParam<std::string> {};
TEST_P(SecureReplicated, EveryReplicaEqualsThePlainRun) {
  const std::string dds = GetParam();
  const std::string tag = "secure_replicated_" + dds;
  const std::string sets = " --set estimator.kind=ensemble --set fusion.mode=consensus" + kSteps;
  const std::string sc = PrivateScenario("default", tag);
  const std::string pki = MakePki(sc, tag, "--consensus");
  const std::string base = ::testing::TempDir() + "/coplan_" + tag;
  const std::string launch = kBin + "coplan-launch --no-figures --config " + sc + " --dds " + dds + sets;
  ASSERT_EQ(Shell(launch + " --out " + base + "/plain"), 0);
  ASSERT_EQ(Shell(launch + " --out " + base + "/secure --security " + pki), 0);
  for (int id = 0; id < 4; ++id) {
    const std::string a = "/agent_" + std::to_string(id) + "/trace.csv";
    ExpectSameTrace(base + "/plain" + a, base + "/secure" + a);
  }
}
INSTANTIATE_TEST_SUITE_P(Vendors, SecureReplicated, ::testing::Values("fast", "cyclone"),
                         [](const auto& i) { return i.param; });

TEST(Defence, RogueSamplesAreRefusedAndCountedWithoutSecurity) {
  const std::string sc = PrivateScenario("default", "defence");
  const std::string base = ::testing::TempDir() + "/coplan_defence";
  // 2500 steps of the default run (a few seconds): the attack lands while it is under way.
  const std::string launch = kBin + "coplan-launch --no-figures --config " + sc + " --set time.steps=2500";
  ASSERT_EQ(Shell(launch + " --out " + base + "/clean"), 0);
  fs::remove_all(base + "/attacked");  // a trace of an earlier run would read as progress
  // NaN cannot travel as JSON: a participant of the test's own publishes NaN samples.
  // First, so that each reader's first refusal (the one logged) is of a NaN sample. It waits for
  // its readers (formation 0's agents, the mapper) for as long as the mission runs: a fixed 20 s
  // once ran out on the CI machine. It returns what went wrong, empty when both were delivered.
  std::atomic<bool> done{false};
  std::shared_future<std::string> nan_rogue =
      std::async(std::launch::async, [&] {
        coplan::TransportOptions o;
        o.name = "rogue";
        coplan::Participant p(o);
        auto ww =
            p.CreateWriter<coplan::wire::Waypoint>({coplan::FormationPartition(0)});  // where formation 0's agents read
        auto pw = p.CreateWriter<coplan::wire::Parameters>();
        // And the hardening issue's valid estimate of 1e12 ppm, in the domain: beyond what the
        // simulated sensor of default.json's truth can read (16,200 ppm, inbound.hpp).
        auto ew = p.CreateWriter<coplan::wire::CenterEstimate>();
        const double nan = std::numeric_limits<double>::quiet_NaN();
        coplan::wire::Waypoint w;
        w.agent_id = 0;
        w.step = 5;
        w.x_m = nan;
        w.y_m = 1;
        w.max_speed_m_s = 1;
        coplan::wire::Parameters q;
        q.formation_id = 0;
        q.step = 5;
        q.terms = "lap";
        q.theta = {nan};
        q.cov = {1};
        const auto slice = std::chrono::milliseconds(200);
        while (!done &&
               !(ww->WaitForMatched(1, slice) && pw->WaitForMatched(1, slice) && ew->WaitForMatched(1, slice))) {}
        if (ww->Matched() < 1 || pw->Matched() < 1 || ew->Matched() < 1)
          return "the NaN publisher's writers matched " + std::to_string(ww->Matched()) + " Waypoint, " +
                 std::to_string(pw->Matched()) + " Parameters and " + std::to_string(ew->Matched()) +
                 " CenterEstimate readers during the whole mission";
        coplan::wire::CenterEstimate e;
        e.formation_id = 0, e.step = 5, e.center_x_m = 1, e.center_y_m = 1, e.valid = true;
        e.q_now[0] = 1e12;
        ww->Write(w);
        pw->Write(q);
        ew->Write(e);
        ww->WaitForAcks(std::chrono::seconds(5));
        pw->WaitForAcks(std::chrono::seconds(5));
        ew->WaitForAcks(std::chrono::seconds(5));
        return std::string();
      }).share();
  auto rogue = std::async(std::launch::async, [&, nan_first = nan_rogue] {
    nan_first.wait();
    int rounds = 0;
    while (!done) {
      // Each waits for a matched reader (a mission process) for up to 2 s, so it is delivered.
      Shell(
          kBin +
          R"(coplan-topic pub Waypoint '{"agent_id": 0, "step": 5, "x_m": 40, "y_m": 40, "max_speed_m_s": 1}' --timeout 2)");
      Shell(
          kBin +
          R"(coplan-topic pub Parameters '{"formation_id": 0, "step": 5, "terms": "lap", "theta": [1e300], "cov": [1], "valid": true}' --timeout 2)");
      Shell(
          kBin +
          R"(coplan-topic pub CenterEstimate '{"formation_id": 0, "step": 5, "center_x_m": 100, "center_y_m": 1, "valid": true}' --timeout 2)");
      ++rounds;
    }
    return rounds;
  });
  // Inside the inbound margin (1 m), outside the domain: admitted, and not followed. From a
  // participant made before the launch, once the formation's four agents listen (so agent 0 is one
  // of them) and the run is past step 10 (its trace is written row by row), for two steps beyond
  // the trace's last row: within the step window of the agents (a step or two ahead of the
  // mapper's rows; the window admits 16 behind and 4 ahead) however late it comes.
  coplan::TransportOptions oo;
  oo.name = "outside";
  coplan::Participant outside_p(oo);
  auto outside_w = outside_p.CreateWriter<coplan::wire::Waypoint>({coplan::FormationPartition(0)});
  auto outside = std::async(std::launch::async, [&] {
    if (!outside_w->WaitForMatched(4, std::chrono::seconds(30))) return 1;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (ReadCsv(base + "/attacked/trace.csv").size() < 10 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));  // poll period of the trace's progress
    coplan::wire::Waypoint w;
    w.agent_id = 0, w.formation_id = 0, w.x_m = -0.5, w.y_m = 1, w.max_speed_m_s = 1;
    w.step = static_cast<int>(ReadCsv(base + "/attacked/trace.csv").size()) + 2;
    outside_w->Write(w);
    return outside_w->WaitForAcks(std::chrono::seconds(5)) ? 0 : 1;
  });
  std::string out;
  const int rc = ShellOut(launch + " --out " + base + "/attacked", &out);
  done = true;
  EXPECT_EQ(outside.get(), 0);
  EXPECT_GT(rogue.get(), 0);
  EXPECT_EQ(nan_rogue.get(), "");
  EXPECT_NE(out.find("coplan/Waypoint sample (x_m: not a finite number)"), std::string::npos)
      << "the NaN waypoint was not refused: " << out;
  EXPECT_NE(out.find("coplan/Parameters sample (theta[] nan"), std::string::npos)
      << "the NaN theta was not refused: " << out;
  ASSERT_EQ(rc, 0) << out;
  ExpectSameTrace(base + "/clean/trace.csv", base + "/attacked/trace.csv");
  const auto s = Summary(base + "/attacked");
  EXPECT_GE(s["refused_Parameters"].get<double>() + s["refused_CenterEstimate"].get<double>() +
                s["agent_rejected_waypoints"].get<double>(),
            1)
      << s.dump();
  // Per reason too: the NaN theta (delivered: its writer waited for the mapper, the one reader).
  EXPECT_GE(s.value("refused_Parameters_theta", 0.0), 1) << s.dump();
  EXPECT_GE(s.value("refused_CenterEstimate_q_now", 0.0), 1) << s.dump();
  EXPECT_NE(out.find("refused a coplan/"), std::string::npos) << "no refusal logged: " << out;
  EXPECT_NE(out.find("at (-0.5, 1) is outside the domain"), std::string::npos)
      << "the agent did not refuse a waypoint outside the domain: " << out;

  // A reading of 1e300 (refused on reception) and a reading for agent 1 at step 4 published
  // before the mission starts (a conflict: the first stands, the second is counted; a sample that
  // comes before the start is held to step 0's window, so step 4 is the furthest it can be): both
  // counted in summary.json, and D-hat stays within the estimation tolerance of the clean run's.
  // The early one comes from a participant of the test's own, made before the launch, which
  // writes as soon as the fusion (the one reader of readings with the paper's estimator) matches:
  // during its start-up, which waits for every process of the mission. Beside them, once the run
  // is past step 30 (its trace is written row by row), a replayed reading of step 1: stale (more
  // than 16 steps old), refused. Each publisher needs about a second to come up and match, so the
  // run must outlast them: every process simulates its truth (--truth each) and the run has 900
  // steps (about 3.5 s here; D-hat at 900 steps is within 1 % of 575's).
  std::string out2;
  fs::remove_all(base + "/conflict");  // a trace of an earlier run would read as progress
  coplan::TransportOptions eo;
  eo.name = "early";
  coplan::Participant early_p(eo);
  // In agent 1's partition, where its readings travel (qos.hpp): without security anyone may write there.
  auto early_w = early_p.CreateWriter<coplan::wire::Measurement>({coplan::AgentPartition(1)});
  auto early = std::async(std::launch::async, [&] {
    coplan::wire::Measurement m;
    m.agent_id = 1, m.step = 4, m.x_m = 1, m.y_m = 1, m.value = 431, m.noise_std = 20, m.valid = true;
    const bool matched = early_w->WaitForMatched(1, std::chrono::seconds(30));
    if (matched) {
      early_w->Write(m);
      early_w->WaitForAcks(std::chrono::seconds(5));
    }
    Shell(
        kBin +
        R"(coplan-topic pub Measurement '{"agent_id": 2, "step": 20, "x_m": 1, "y_m": 1, "value": 1e300, "noise_std": 20, "valid": true}' --timeout 10)");
    return matched;
  });
  auto replay = std::async(std::launch::async, [&] {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (ReadCsv(base + "/conflict/trace.csv").size() < 30 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // poll period of the trace's progress
    Shell(
        kBin +
        R"(coplan-topic pub Measurement '{"agent_id": 3, "step": 1, "x_m": 1, "y_m": 1, "value": 431, "noise_std": 20, "valid": true}' --timeout 10)");
  });
  const int rc2 = ShellOut(launch + " --truth each --set time.steps=900 --out " + base + "/conflict", &out2);
  EXPECT_TRUE(early.get()) << "the early reading's writer never matched the fusion";
  replay.get();
  ASSERT_EQ(rc2, 0) << out2;
  EXPECT_NE(out2.find("coplan/Measurement sample (step 1: stale, more than 16 steps before"), std::string::npos)
      << "the replayed reading was not refused as stale: " << out2;
  const auto c = Summary(base + "/conflict");
  // The clean run of the same length (coplan-sim: the lockstep run's equal): D-hat at 2500 steps
  // is 15 % below its 900 steps' value, so the 2500-step clean run above is no reference here.
  ASSERT_EQ(
      Shell(kBin + "coplan-sim --no-figures --config " + sc + " --set time.steps=900 --out " + base + "/clean900"), 0);
  const auto clean = Summary(base + "/clean900");
  EXPECT_GE(c["fusion_conflicting_readings"].get<double>(), 1) << c.dump() << "\n" << out2;
  EXPECT_GE(c["fusion_refused_Measurement"].get<double>(), 2) << c.dump();  // the 1e300 and the stale one
  const double d = c["theta"]["lap"]["estimate"].get<double>(), d0 = clean["theta"]["lap"]["estimate"].get<double>();
  EXPECT_LE(std::abs(d - d0), 0.10 * std::abs(d0)) << "D-hat " << d << " vs the clean run's " << d0;
}

// Four in-domain Waypoints for a step far ahead, one for each agent of formation 0, written
// while a lockstep mission runs, in plain mode and in secure mode with formation 0's planner's
// own certificate (the grant lets it write them): refused on reception as from the future (the
// mission's step is what the agents' statuses show, not what one sample says), counted, logged;
// no agent skips ahead, the trace equals the clean run's, exit 0. Before, every agent "rejoined"
// at the rogue step and the run failed. The rogue step is 10 before the end, written once the run
// is past step 30 by a participant made before the launch (its discovery and handshakes done
// while the mission starts); the test checks the run was still short of that step then, or it
// would prove nothing. 1500 steps (a few seconds); secure Fast DDS runs about 40 steps a second
// here, so 1000 there (the rogue's handshakes with the four agents took over 10 s on a loaded
// machine: 400 steps once ended first).
class FutureWaypoints : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

TEST_P(FutureWaypoints, NeitherMoveNorStopALockstepMission) {
  const auto [dds, secure] = GetParam();
  const int steps = secure && dds == "fast" ? 1000 : 1500, rogue_step = steps - 10;
  const std::string tag = std::string("future_") + dds + (secure ? "_secure" : "");
  const std::string sc = PrivateScenario("default", tag);
  const std::string base = ::testing::TempDir() + "/coplan_" + tag;
  const std::string pki = secure ? MakePki(sc, tag) : "";
  const std::string launch = kBin + "coplan-launch --no-figures --config " + sc + " --dds " + dds +
                             " --set time.steps=" + std::to_string(steps) + (secure ? " --security " + pki : "");
  ASSERT_EQ(Shell(launch + " --out " + base + "/clean"), 0);
  fs::remove_all(base + "/attacked");  // a trace of an earlier run would read as progress
  coplan::TransportOptions o;
  ASSERT_TRUE(coplan::ParseVendor(dds, &o.vendor));
  o.name = "rogue";
  if (secure) o.security = {pki, "coplan-planner-0"};
  coplan::Participant rp(o);
  auto rogue = rp.CreateWriter<coplan::wire::Waypoint>({coplan::FormationPartition(0)});
  auto attack = std::async(std::launch::async, [&]() -> std::pair<std::string, size_t> {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (ReadCsv(base + "/attacked/trace.csv").size() < 30 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // poll period of the trace's progress
    if (!rogue->WaitForMatched(4, std::chrono::seconds(20))) return {"the rogue writer matched no four agents", 0};
    const size_t rows = ReadCsv(base + "/attacked/trace.csv").size();
    for (int a = 0; a < 4; ++a) {
      coplan::wire::Waypoint w;
      w.agent_id = a, w.formation_id = 0, w.step = rogue_step, w.x_m = 3.4, w.y_m = 3.4, w.max_speed_m_s = 1;
      rogue->Write(w);
    }
    rogue->WaitForAcks(std::chrono::seconds(5));
    return {"", rows};
  });
  std::string out;
  const int rc = ShellOut(launch + " --out " + base + "/attacked", &out);
  const auto [rogue_error, rows_then] = attack.get();
  ASSERT_EQ(rogue_error, "");
  ASSERT_LT(rows_then, static_cast<size_t>(rogue_step - coplan::kLockstepAhead))
      << "the rogue waypoints went out after the run had reached their step: not a test";
  ASSERT_EQ(rc, 0) << out;
  ExpectSameTrace(base + "/clean/trace.csv", base + "/attacked/trace.csv");
  EXPECT_EQ(out.find("rejoining at step"), std::string::npos) << out;
  EXPECT_NE(out.find("refused a coplan/Waypoint sample (step " + std::to_string(rogue_step) + ": more than"),
            std::string::npos)
      << out;
  // Every agent of the formation reads the partition and refuses the four; each is counted once,
  // by the agent it names (it was 16: once per agent of the formation).
  EXPECT_EQ(Summary(base + "/attacked")["agent_rejected_waypoints"].get<double>(), 4);
}

INSTANTIATE_TEST_SUITE_P(Modes, FutureWaypoints,
                         ::testing::Combine(::testing::Values("fast", "cyclone"), ::testing::Bool()),
                         [](const auto& i) {
                           return std::get<0>(i.param) + (std::get<1>(i.param) ? "_secure" : "_plain");
                         });

// Capture buffer: the whole exchange's traffic (both processes' discovery, a few hundred packets,
// each counted twice, as sent and as received on lo) fits many times over, so a capture thread
// that is not scheduled for a while on a loaded machine loses nothing.
constexpr int kCaptureBufferBytes = 32 << 20;

struct Capture {
  bool ok = false;       // a raw socket could be opened and bound
  unsigned dropped = 0;  // packets the kernel dropped from the capture (PACKET_STATISTICS)
  std::string bytes;     // every captured packet, concatenated
};

// Captures every packet on the namespace's loopback while f runs.
Capture CaptureLoopback(const std::function<void()>& f) {
  Capture cap;
  const int s = socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
  if (s < 0) return cap;
  sockaddr_ll sll{};
  sll.sll_family = AF_PACKET;
  sll.sll_protocol = htons(ETH_P_ALL);
  sll.sll_ifindex = static_cast<int>(if_nametoindex("lo"));
  timeval tv{0, 100000};
  setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  const int buffer = kCaptureBufferBytes;
  if (setsockopt(s, SOL_SOCKET, SO_RCVBUFFORCE, &buffer, sizeof buffer) != 0)  // needs CAP_NET_ADMIN
    setsockopt(s, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);              // else up to rmem_max
  if (bind(s, reinterpret_cast<sockaddr*>(&sll), sizeof sll) != 0) {
    close(s);
    return cap;
  }
  std::atomic<bool> stop{false};
  std::thread reader([&] {
    std::vector<char> buf(65536);
    // Reads until the queue is empty after f has returned: a capture thread that fell behind still
    // holds the last packets (the sample itself comes late), which a loop ending on `stop` alone lost.
    for (;;) {
      const ssize_t n = recv(s, buf.data(), buf.size(), 0);
      if (n > 0) cap.bytes.append(buf.data(), static_cast<size_t>(n));
      else if (stop) break;  // a receive timed out (100 ms with nothing queued) after f returned
    }
  });
  f();
  stop = true;
  reader.join();
  tpacket_stats stats{};
  socklen_t len = sizeof stats;
  if (getsockopt(s, SOL_PACKET, PACKET_STATISTICS, &stats, &len) == 0) cap.dropped = stats.tp_drops;
  close(s);
  cap.ok = true;
  return cap;
}

class Wire : public ::testing::TestWithParam<std::string> {};

// A marker reading published by an agent's identity and received by the operator's: absent from
// every captured packet in secure mode, present in plain mode (the positive control).
TEST_P(Wire, NoPayloadIsReadableWhenSecure) {
  const std::string dds = GetParam();
  const std::string sc = PrivateScenario("default", "wire_" + dds);
  const std::string pki = MakePki(sc, "wire_" + dds);
  const double marker = 12345.678901234;
  std::string marker_bytes(sizeof marker, '\0');
  std::memcpy(&marker_bytes[0], &marker, sizeof marker);  // CDR little-endian, as on this host
  // One exchange under capture. A capture the kernel dropped packets from proves nothing either way
  // (the marker may have been in a dropped packet), so it is taken again, up to kCaptureAttempts.
  constexpr int kCaptureAttempts = 3;
  auto exchange = [&](const std::string& sec_pub, const std::string& sec_echo, std::string* echoed) {
    Capture cap;
    for (int attempt = 0; attempt < kCaptureAttempts; ++attempt) {
      cap = CaptureLoopback([&] {
        auto echo = std::async(std::launch::async, [&] {
          std::string out;
          ShellOut(kBin + "coplan-topic echo Measurement --count 1 --timeout 20 --dds " + dds + sec_echo, &out);
          return out;
        });
        std::string out;
        ShellOut(
            kBin + "coplan-topic pub --dds " + dds + sec_pub +
                R"( Measurement '{"agent_id": 0, "step": 1, "x_m": 1, "y_m": 1, "value": 12345.678901234, "noise_std": 20, "valid": true}' --timeout 20)",
            &out);
        *echoed = echo.get();
      });
      if (!cap.ok || cap.dropped == 0) break;
      std::cerr << "the capture lost " << cap.dropped << " packets; the exchange is taken again\n";
    }
    return cap;
  };
  std::string echoed;
  const Capture plain = exchange("", "", &echoed);
  if (!plain.ok) GTEST_SKIP() << "no raw socket on loopback here (needs CAP_NET_RAW)";
  ASSERT_NE(echoed.find("12345.678901234"), std::string::npos) << "plain exchange failed: " << echoed;
  ASSERT_EQ(plain.dropped, 0u) << "the capture lost packets in each of " << kCaptureAttempts << " attempts";
  EXPECT_NE(plain.bytes.find(marker_bytes), std::string::npos)
      << "positive control: the marker should be on the wire in plain mode (" << plain.bytes.size()
      << " bytes captured)";
  const Capture secure = exchange(" --security " + pki + " --identity coplan-agent-0", " --security " + pki, &echoed);
  ASSERT_NE(echoed.find("12345.678901234"), std::string::npos) << "secure exchange failed: " << echoed;
  ASSERT_EQ(secure.dropped, 0u) << "the capture lost packets in each of " << kCaptureAttempts << " attempts";
  EXPECT_GT(secure.bytes.size(), 1000u);
  EXPECT_EQ(secure.bytes.find(marker_bytes), std::string::npos) << "the marker is readable on the wire in secure mode";
}

INSTANTIATE_TEST_SUITE_P(Vendors, Wire, ::testing::Values("fast", "cyclone"), [](const auto& i) { return i.param; });

// Bad material: each refused before anything starts, exit 2, naming the file.
TEST(Security, BadMaterialExitsTwoNamingTheFile) {
  const std::string sc = PrivateScenario("default", "bad_pki");
  const std::string pki = MakePki(sc, "bad_pki");
  const std::string other = MakePki(sc, "bad_pki_other");  // another mission's CAs
  const std::string agent = pki + "/coplan-agent-1";
  auto expect_refused = [&](const std::string& what, const std::string& needle) {
    std::string out;
    EXPECT_EQ(ShellOut(kBin + "coplan-launch --no-figures --config " + sc + " --out " + ::testing::TempDir() +
                           "/bad_pki_out --security " + pki,
                       &out),
              2)
        << what << ": " << out;
    EXPECT_NE(out.find(needle), std::string::npos) << what << ": " << out;
  };
  // The CA keys are not in the folder a mission reads; one put there is refused, named.
  EXPECT_TRUE(fs::exists(pki + ".ca/identity_ca_key.pem"));
  EXPECT_FALSE(fs::exists(pki + "/private"));
  fs::copy_file(pki + ".ca/permissions_ca_key.pem", pki + "/permissions_ca_key.pem");
  expect_refused("a CA key in the mission's folder", "permissions_ca_key.pem: a CA's private key is in the folder");
  fs::remove(pki + "/permissions_ca_key.pem");
  // A grant that expired (validly signed by the mission's permissions CA): refused with the date.
  {
    fs::copy_file(agent + "/permissions.p7s", agent + "/permissions.p7s.good");
    std::string out;
    ASSERT_EQ(ShellOut("sed -E 's|<not_after>[^<]*</not_after>|<not_after>2020-01-02T00:00:00</not_after>|' " + agent +
                           "/permissions.xml > " + agent + "/expired.xml && openssl smime -sign -in " + agent +
                           "/expired.xml -text -out " + agent + "/permissions.p7s -signer " + pki +
                           "/permissions_ca.pem -inkey " + pki + ".ca/permissions_ca_key.pem",
                       &out),
              0)
        << out;
    expect_refused("expired permissions", "coplan-agent-1/permissions.p7s: expired on 2020-01-02T00:00:00 (UTC)");
    fs::rename(agent + "/permissions.p7s.good", agent + "/permissions.p7s");
  }
  // A certificate of another CA (the mission's CA replaced: every old certificate is revoked).
  fs::copy_file(agent + "/cert.pem", agent + "/cert.pem.good");
  fs::copy_file(other + "/coplan-agent-1/cert.pem", agent + "/cert.pem", fs::copy_options::overwrite_existing);
  expect_refused("foreign certificate", "coplan-agent-1/cert.pem: not issued by");
  fs::rename(agent + "/cert.pem.good", agent + "/cert.pem");
  // A key that is not the certificate's.
  fs::copy_file(agent + "/key.pem", agent + "/key.pem.good");
  fs::copy_file(pki + "/coplan-agent-2/key.pem", agent + "/key.pem", fs::copy_options::overwrite_existing);
  expect_refused("mismatched key", "coplan-agent-1/key.pem: does not match");
  fs::rename(agent + "/key.pem.good", agent + "/key.pem");
  // Tampered permissions: an agent granting itself Waypoint.
  {
    std::string p7 = Slurp(agent + "/permissions.p7s");
    const size_t at = p7.find("<topic>coplan/Measurement</topic>");
    ASSERT_NE(at, std::string::npos);
    p7.replace(at, std::strlen("<topic>coplan/Measurement</topic>"), "<topic>coplan/Waypoint</topic>   ");
    std::ofstream(agent + "/permissions.p7s", std::ios::trunc) << p7;
  }
  expect_refused("tampered permissions", "coplan-agent-1/permissions.p7s: its signature does not verify");
  {
    // runtime.security in the scenario (relative to the scenario file) stands for --security.
    nlohmann::json j = ReadJson(sc);
    j["runtime"]["security"] = fs::relative(pki, fs::path(sc).parent_path()).string();
    const std::string with_key = fs::path(sc).parent_path().string() + "/with_security.json";
    std::ofstream(with_key) << j.dump(2);
    std::string out;
    EXPECT_EQ(ShellOut(kBin + "coplan-launch --no-figures --config " + with_key + " --out " + ::testing::TempDir() +
                           "/bad_pki_out",
                       &out),
              2)
        << out;
    EXPECT_NE(out.find("coplan-agent-1/permissions.p7s: its signature does not verify"), std::string::npos) << out;
  }
  // An expired certificate: issued by the mission's CA, valid for one day in 2020.
  const std::string cnf = agent + "/ca.cnf";
  std::ofstream(cnf) << "[ca]\ndefault_ca = x\n[x]\ndatabase = " << agent << "/index.txt\nnew_certs_dir = " << agent
                     << "\nserial = " << agent
                     << "/serial\ndefault_md = sha256\npolicy = p\n[p]\ncommonName = supplied\n";
  std::ofstream(agent + "/index.txt").close();
  std::ofstream(agent + "/serial") << "1000\n";
  std::string out;
  ASSERT_EQ(ShellOut("openssl req -new -key " + agent + "/key.pem -subj /CN=coplan-agent-1 -out " + agent +
                         "/req.pem && openssl ca -batch -config " + cnf + " -cert " + pki +
                         "/identity_ca.pem -keyfile " + pki + ".ca/identity_ca_key.pem -startdate 20200101000000Z" +
                         " -enddate 20200102000000Z -in " + agent + "/req.pem -out " + agent + "/cert.pem",
                     &out),
            0)
      << out;
  expect_refused("expired certificate", "coplan-agent-1/cert.pem: expired");
  // Mixed vendors with security: refused, with the reason.
  EXPECT_EQ(
      ShellOut(kBin + "coplan-launch --no-figures --config " + sc + " --out /tmp/x --dds mixed --security " + other,
               &out),
      2)
      << out;
  EXPECT_NE(out.find("DH key agreement"), std::string::npos) << out;
  for (const auto& d : {pki, other}) {
    fs::remove_all(d);
    fs::remove_all(d + ".ca");
  }
}

}  // namespace
