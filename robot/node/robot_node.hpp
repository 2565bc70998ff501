#pragma once
#include <string>
#include <vector>

#include "coplan/node.hpp"

namespace coplan {

struct RobotArgs {
  int id = 0;                           // the agent this robot carries
  std::string pty;                      // --pty PATH: readings served as a K30 there, not on coplan/SensorReading
  std::vector<std::string> k30_faults;  // "crc@STEP", "silent@STEP:SECONDS", "close@STEP:SECONDS" (with --pty)
  // --ros2: ROS 2's robot topics under agent.ros2's namespace: geometry_msgs/Twist in (cmd_vel,
  // halted after runtime.agent_timeout_s without one), nav_msgs/Odometry and olfaction_msgs/GasSensor out.
  bool ros2 = false;
  std::string report;  // --report FILE: a JSON of how it was commanded and when and why it stopped
};

// Runs the stand-in robot until the mission's last step has passed (or SIGINT/SIGTERM).
int RunRobotSim(const NodeArgs& a, const RobotArgs& r);

}  // namespace coplan
