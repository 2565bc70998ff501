#pragma once
#include <string>
#include <vector>

#include "coplan/node.hpp"

namespace coplan {

struct RobotArgs {
  int id = 0;                           // the agent this robot carries
  std::string pty;                      // --pty PATH: readings served as a K30 there, not on coplan/SensorReading
  std::vector<std::string> k30_faults;  // "crc@STEP", "silent@STEP:SECONDS", "close@STEP:SECONDS" (with --pty)
};

// Runs the stand-in robot until the mission's last step has passed (or SIGINT/SIGTERM).
int RunRobotSim(const NodeArgs& a, const RobotArgs& r);

}  // namespace coplan
