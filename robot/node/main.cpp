#include <CLI/CLI.hpp>

#include "robot_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "A stand-in robot stack for one coplan agent: drives to its MotionGoal, publishes Pose and SensorReading (or a "
      "K30 on a pty)",
      "coplan-robot-sim"};
  coplan::NodeArgs a;
  coplan::RobotArgs r;
  coplan::AddNodeOptions(app, &a);
  coplan::AddTruthFileOption(app, &a);
  app.add_option("--id", r.id, "the agent this robot carries (global agent id)")
      ->required()
      ->check(CLI::NonNegativeNumber);
  app.add_option(
      "--pty", r.pty,
      "serve the readings as a SenseAir K30 on a pseudo-terminal linked at this path (for agent.sensor = k30)");
  app.add_option("--k30-fault", r.k30_faults,
                 "with --pty: crc@STEP (one corrupted reply), silent@STEP:SECONDS (no reply), close@STEP:SECONDS (the "
                 "device gone, then back)");
  app.add_flag("--ros2", r.ros2,
               "speak ROS 2's robot topics (agent.ros2): follow geometry_msgs/Twist on cmd_vel (stopping after "
               "runtime.agent_timeout_s without one), publish nav_msgs/Odometry and olfaction_msgs/GasSensor");
  app.add_option("--report", r.report, "write how the robot was commanded, and when and why it stopped, to this JSON");
  return coplan::RunNodeMain(app, argc, argv, [&] { return coplan::RunRobotSim(a, r); });
}
