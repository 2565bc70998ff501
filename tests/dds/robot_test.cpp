// Robots in the loop, as a user runs them: coplan-launch --robots starts one
// coplan-robot-sim per agent (or a robot stack of the user's drives it), the agents read the
// robots' SensorReading and Pose (or a K30 on a pseudo-terminal) and send MotionGoal. Real time,
// inside this test's private network namespace.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../run_test_util.hpp"

namespace {

using namespace coplan::testing;

// Rate 20: a step is 50 ms of the wall clock (the robots' pose at 20 Hz: one per step). 300 steps
// (15 s): the ensemble's D-hat has settled by then (coplan-sim default: within 2 % of its final).
constexpr double kRobotRate = 20;
constexpr int kRobotSteps = 300;
constexpr double kDOfSimulated = 0.10;  // the acceptance bound: D-hat within 10 % of the simulated agents' run
constexpr double kMapSlack = 0.10;      // the acceptance bound: final relative RMSE within 0.1 of it

const std::string kSets = " --set estimator.kind=ensemble --set time.steps=" + std::to_string(kRobotSteps);
const std::string kRealtime = " --mode realtime --set runtime.rate=" + std::to_string(kRobotRate);

// The simulated agents' run of the same scenario (coplan-sim, lockstep): what the robots' is held to.
nlohmann::json Reference(const std::string& sc, const std::string& dir, const std::string& sets) {
  EXPECT_EQ(Shell(kBin + "coplan-sim --quiet --no-figures --config " + sc + " --out " + dir + "/sim" + sets), 0);
  return Summary(dir + "/sim");
}

// The number after `what` in a line of the log that starts with `who` (-1: no such line).
long long CountIn(const std::string& log, const std::string& who, const std::string& what) {
  const std::regex re(who + "[^\n]*?(\\d+) " + what);
  std::smatch m;
  return std::regex_search(log, m, re) ? std::stoll(m[1]) : -1;
}

void ExpectNearReference(const nlohmann::json& s, const nlohmann::json& ref) {
  const double d = s["theta"]["lap"]["estimate"], d_ref = ref["theta"]["lap"]["estimate"];
  EXPECT_LE(std::abs(d - d_ref) / d_ref, kDOfSimulated) << "D-hat " << d << ", simulated agents " << d_ref;
  EXPECT_LE(s["rmse"]["final_rel"].get<double>(), ref["rmse"]["final_rel"].get<double>() + kMapSlack);
  std::printf("[ figures  ] D-hat %.5f (simulated agents %.5f), final_rel %.4f (%.4f)\n", d, d_ref,
              s["rmse"]["final_rel"].get<double>(), ref["rmse"]["final_rel"].get<double>());
}

// --robots sim: robots with 1 cm of pose noise and a controller lag of one step (robot.*
// defaults) map the plume as the simulated agents do.
TEST(Robots, SimulatedRobotsMapAsTheSimulatedAgents) {
  const std::string sc = PrivateScenario("default", "robots_sim");
  const std::string dir = ::testing::TempDir() + "/coplan_robots_sim_run";
  std::filesystem::remove_all(dir);
  const auto ref = Reference(sc, dir, kSets);
  std::string log;
  ASSERT_EQ(ShellOut(kBin + "coplan-launch --no-figures --config " + sc + " --out " + dir + "/robots --robots sim" +
                         kRealtime + kSets,
                     &log),
            0)
      << log;
  ExpectNearReference(Summary(dir + "/robots"), ref);
  for (int id = 0; id < 4; ++id) {
    const std::string robot = "coplan-robot-sim " + std::to_string(id) + ":";
    EXPECT_GE(CountIn(log, robot, "goals"), kRobotSteps - 2) << "the robot was not driven\n" << log;  // one goal a step
    EXPECT_EQ(CountIn(log, "coplan-agent " + std::to_string(id) + ": robot link:", "steps"), kRobotSteps) << log;
  }
  ExpectNothingLeft(sc);
}

// The robot reports of --robots sim-ros2 (coplan-robot-sim --ros2 --report).
nlohmann::json RobotReport(const std::string& dir, int id) {
  std::ifstream f(dir + "/robot_" + std::to_string(id) + ".json");
  EXPECT_TRUE(f.good()) << dir << ": no report of robot " << id;
  return f.good() ? nlohmann::json::parse(f) : nlohmann::json::object();
}

// --robots sim-ros2: the same robots on ROS 2's topics (nav_msgs/Odometry and
// olfaction_msgs/GasSensor in, geometry_msgs/Twist from the agents' tracking controllers out) map
// as the simulated agents do, and each stands still (a zero Twist) within a step of the end.
TEST(Robots, Ros2RobotsMapAsTheSimulatedAgentsAndStopWhenTheMissionEnds) {
  const std::string sc = PrivateScenario("default", "robots_ros2");
  const std::string dir = ::testing::TempDir() + "/coplan_robots_ros2_run";
  std::filesystem::remove_all(dir);
  const auto ref = Reference(sc, dir, kSets);
  std::string log;
  ASSERT_EQ(ShellOut(kBin + "coplan-launch --no-figures --config " + sc + " --out " + dir +
                         "/robots --robots sim-ros2" + kRealtime + kSets,
                     &log),
            0)
      << log;
  ExpectNearReference(Summary(dir + "/robots"), ref);
  for (int id = 0; id < 4; ++id) {
    const nlohmann::json r = RobotReport(dir + "/robots", id);
    EXPECT_EQ(r.value("stop_reason", ""), "zero twist") << r.dump();
    const double end = r.value("mission_end_s", 0.0), step = r.value("step_s", 1.0);
    EXPECT_LE(std::abs(r.value("stopped_s", -1.0) - end), step) << "robot " << id << " did not stop within a step of "
                                                                << "the mission's end: " << r.dump();
    EXPECT_FALSE(r.value("moving_at_exit", true));
    EXPECT_GE(CountIn(log, "coplan-agent " + std::to_string(id) + ": robot link:", "Twists sent"), kRobotSteps) << log;
  }
  ExpectNothingLeft(sc);
}

// A ROS 2 robot whose agent is killed stops within runtime.agent_timeout_s: its cmd_vel watchdog
// halts it; the others go on to the end and stop there.
TEST(Robots, ARos2RobotStopsWithinTheTimeoutOfItsAgentsDeath) {
  const std::string sc = PrivateScenario("default", "robots_ros2_kill");
  const std::string dir = ::testing::TempDir() + "/coplan_robots_ros2_kill_run";
  std::filesystem::remove_all(dir);
  constexpr double kTimeoutS = 1.0;
  // The acceptance's bound: the robot halts within the timeout of its agent's last Twist (its
  // watchdog fires at 3/4 of it, leaving the rest for a late wake-up under load).
  std::string log;
  ASSERT_EQ(ShellOut(kBin + "coplan-launch --no-figures --config " + sc + " --out " + dir +
                         " --robots sim-ros2 --kill-agent 1@40" + kRealtime +
                         " --set time.steps=120 --set runtime.agent_timeout_s=" + std::to_string(kTimeoutS),
                     &log),
            0)
      << log;
  const nlohmann::json killed = RobotReport(dir, 1);
  EXPECT_EQ(killed.value("stop_reason", ""), "watchdog") << killed.dump() << "\n" << log;
  EXPECT_LE(killed.value("stop_wall_after_last_twist_s", 99.0), kTimeoutS) << killed.dump();
  // In mission time: killed at step 40, stopped within the timeout's steps (rate x timeout) after.
  EXPECT_LT(killed.value("stopped_s", 999.0), 40 + kRobotRate * kTimeoutS)
      << "robot 1 went on long after its agent was killed at step 40";
  for (int id : {0, 2, 3}) {
    const nlohmann::json r = RobotReport(dir, id);
    EXPECT_LE(std::abs(r.value("stopped_s", -1.0) - r.value("mission_end_s", 0.0)), r.value("step_s", 1.0)) << r.dump();
  }
  ExpectNothingLeft(sc);
}

// --robots k30-pty on three of the four agents (agent 0 simulated: a mixed team): the agents'
// serial driver reads the robots' K30 byte streams; a corrupted reply, a sensor silent for 5 s and
// the device closed for 2 s are counted and reported, and the mission goes on to the same map.
TEST(Robots, K30OverAPtyCountsItsFaultsAndTheMissionGoesOn) {
  const std::string sc = PrivateScenario("default", "robots_k30");
  const std::string dir = ::testing::TempDir() + "/coplan_robots_k30_run";
  std::filesystem::remove_all(dir);
  // The whole mission: the faults cost agent 2 a third of a 300-step run's readings, after which
  // D-hat had not settled again by step 300 (measured -15 % once; at 575 steps the bench's worst
  // k30-pty run without faults is 4 %).
  const std::string sets = " --set estimator.kind=ensemble";
  const auto ref = Reference(sc, dir, sets);
  std::string log;
  ASSERT_EQ(
      ShellOut(kBin + "coplan-launch --no-figures --config " + sc + " --out " + dir + "/robots --robots k30-pty:1,2,3" +
                   kRealtime + sets + " --k30-fault 1:crc@60 --k30-fault 2:silent@100:5 --k30-fault 3:close@150:2",
               &log),
      0)
      << log;
  const auto s = Summary(dir + "/robots");
  ExpectNearReference(s, ref);
  const std::regex crc("coplan-agent 1: K30 readings \\d+, timeouts \\d+, CRC errors ([1-9]\\d*)");
  EXPECT_TRUE(std::regex_search(log, crc)) << "the corrupted reply was not counted\n" << log;
  const std::regex silent("coplan-agent 2: K30 readings \\d+, timeouts ([1-9]\\d*)");
  EXPECT_TRUE(std::regex_search(log, silent)) << "the silent sensor was not counted\n" << log;
  const std::regex gone("coplan-agent 3: K30 readings \\d+, timeouts \\d+, CRC errors \\d+, disconnects ([1-9]\\d*)");
  EXPECT_TRUE(std::regex_search(log, gone)) << "the closed device was not counted\n" << log;
  // 5 s silent at 20 steps a second: about 100 steps without a fresh reading, each an invalid
  // measurement (the reading older than agent.max_age_s), none a reused value.
  const long long stale2 = CountIn(log, "coplan-agent 2: robot link:", "invalid measurements");
  EXPECT_GE(stale2, 5 * kRobotRate * 0.8) << log;
  EXPECT_GE(s["invalid_measurements"].get<double>(), stale2);  // the mapper's ensemble counted them
  EXPECT_EQ(CountIn(log, "coplan-agent 0: robot link:", "steps"), -1) << "agent 0 is simulated: no robot link";
  ExpectNothingLeft(sc);
}

// A reading older than agent.max_age_s when the step samples it makes the step's measurement
// invalid (never the old value reused), and the fusion counts it: the robots' sensor at 2 Hz
// (a reading every 10 steps at rate 20) with a limit of 0.2 s (4 steps) leaves about 6 steps in
// 10 without a fresh reading.
TEST(Robots, AStaleReadingIsAnInvalidMeasurementTheFusionCounts) {
  constexpr int kSteps = 100;
  constexpr double kStaleShare = (0.5 - 0.2) / 0.5;
  constexpr double kShareSlack =
      0.15;  // the readings' phase against the steps' (unsynchronised clocks) moves it a step either way
  const std::string sc = PrivateScenario("default", "robots_stale");
  const std::string dir = ::testing::TempDir() + "/coplan_robots_stale_run";
  std::filesystem::remove_all(dir);
  std::string log;
  ASSERT_EQ(ShellOut(kBin + "coplan-launch --no-figures --config " + sc + " --out " + dir + " --robots sim" +
                         kRealtime + " --set time.steps=" + std::to_string(kSteps) +
                         " --set robot.sensor_rate_hz=2 --set agent.max_age_s=0.2",
                     &log),
            0)
      << log;
  long long invalid = 0;
  for (int id = 0; id < 4; ++id) {
    const std::string who = "coplan-agent " + std::to_string(id) + ": robot link:";
    const long long n = CountIn(log, who, "invalid measurements");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(log, m, std::regex(who + "[^\n]*reading missing \\d+, stale (\\d+)"))) << log;
    const long long stale = std::stoll(m[1]);
    EXPECT_NEAR(static_cast<double>(n) / kSteps, kStaleShare, kShareSlack) << log;
    EXPECT_GE(stale, n - 2) << "the invalid ones are the stale readings (and the first steps' missing ones)\n" << log;
    invalid += n;
  }
  EXPECT_GE(Summary(dir)["fusion_rejected_readings"].get<double>(), static_cast<double>(invalid));
  ExpectNothingLeft(sc);
}

// The example robot program (examples/external_robot/external_robot.cpp, the one docs/DEPLOYING.md
// "Bringing your own robot" points to) drives agent 3 of a mission whose other agents are
// simulated (--robots external:3).
TEST(Robots, TheExampleRobotProgramDrivesAnAgent) {
  std::ifstream docs_in(std::string(COPLAN_SOURCE_DIR) + "/docs/DEPLOYING.md");
  const std::string docs((std::istreambuf_iterator<char>(docs_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(docs.find("examples/external_robot/external_robot.cpp"), std::string::npos)
      << "docs/DEPLOYING.md does not point to the example robot program";
  ASSERT_TRUE(std::filesystem::exists(std::string(COPLAN_SOURCE_DIR) + "/examples/external_robot/external_robot.cpp"));
  constexpr int kSteps = 100;
  const std::string sc = PrivateScenario("default", "robots_external");
  const std::string dir = ::testing::TempDir() + "/coplan_robots_external_run";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  // Agent 3's slot in the default formation (centre (0.8, 1.0), radius 0.3, at -120 degrees).
  const std::string start = "0.65 0.7401923788646684";
  // The robot runs for the launcher's 4 s start-up delay, the mission's 5 s and some slack.
  constexpr int kRobotSeconds = 14;
  std::string log;
  ASSERT_EQ(ShellOut("sh -c '" + kBin + "external_robot 3 " + start + " " + std::to_string(kRobotSeconds) + " > " +
                         dir + "/robot.log & " + kBin + "coplan-launch --no-figures --config " + sc + " --out " + dir +
                         "/out --robots external:3" + kRealtime + " --set time.steps=" + std::to_string(kSteps) +
                         "; rc=$?; wait; exit $rc'",
                     &log),
            0)
      << log;
  std::ifstream robot_in(dir + "/robot.log");
  const std::string robot((std::istreambuf_iterator<char>(robot_in)), std::istreambuf_iterator<char>());
  // About one goal a step: its reader keeps the latest goal only (depth 1), and two goals between
  // two of its 20 Hz takes leave one.
  constexpr double kGoalsTaken = 0.9;
  EXPECT_GE(CountIn(robot, "external robot 3:", "goals"), kGoalsTaken * kSteps) << robot;
  EXPECT_EQ(robot.find("at (" + std::string("0.650, 0.740)")), std::string::npos) << "the robot never moved: " << robot;
  EXPECT_LE(CountIn(log, "coplan-agent 3: robot link:", "invalid measurements"), 2)
      << log;  // its readings and poses used
  EXPECT_EQ(CountIn(log, "coplan-agent 0: robot link:", "steps"), -1) << "agent 0 is simulated";
  // The paper's pipeline (the default) on a robot whose pose has a covariance: said, once.
  const std::string said = "coplan-fusion 0: warning: agent 3 is on a robot";
  EXPECT_NE(log.find(said), std::string::npos) << log;
  EXPECT_EQ(log.find(said, log.find(said) + 1), std::string::npos) << log;
  ExpectNothingLeft(sc);
}

// Bad robot options exit 2 naming the option and the value, before any mission starts.
TEST(Robots, BadRobotOptionsExitTwoNamingTheValue) {
  const std::string sc = kScenarios + "default.json";
  const std::string launch =
      kBin + "coplan-launch --config " + sc + " --out " + ::testing::TempDir() + "/coplan_robots_bad";
  const std::string robot = kBin + "coplan-robot-sim --config " + sc;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {launch + " --mode realtime --robots wheels", "--robots wheels: unknown kind 'wheels'"},
      {launch + " --robots sim", "--robots sim: needs --mode realtime"},
      {launch + " --mode realtime --robots sim:1,9", "'9' is not an agent id (0..3)"},
      {launch + " --mode realtime --robots sim --k30-fault 1:crc@3", "--k30-fault 1:crc@3: needs --robots k30-pty"},
      {launch + " --mode realtime --robots k30-pty:1 --k30-fault 2:crc@3", "ID an agent on a robot"},
      {robot + " --id 9 --mode realtime", "--id 9: the scenario has agents 0..3"},
      {robot + " --id 0", "runtime.mode is lockstep"},
      {robot + " --id 0 --mode realtime --k30-fault silent@3", "--k30-fault silent@3: expected"},
      {robot + " --id 0 --mode realtime --k30-fault crc@3", "--k30-fault: needs --pty"},
  };
  for (const auto& [cmd, want] : cases) {
    std::string out;
    EXPECT_EQ(ShellOut(cmd, &out), 2) << cmd << "\n" << out;
    EXPECT_NE(out.find(want), std::string::npos) << cmd << "\n" << out;
  }
}

}  // namespace
