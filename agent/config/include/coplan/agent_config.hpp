// The agent role's options from a scenario (sensor.*, agent.*): the simulated sensor and where
// the agent's readings, pose and motion come from.
#pragma once
#include <string>

#include "coplan/sensor.hpp"

#include "scenario.pb.h"

namespace coplan {

// Throws ConfigError naming the key when the role's keys are not consistent (ValidateAgentKeys).
SensorOptions SensorOptionsFor(const config::Scenario& s);
void ValidateAgentKeys(const config::Scenario& s);

// Agent `id`'s robot's ROS 2 topics (agent.ros2: its namespace with {id} replaced), as DDS names.
struct Ros2RobotTopics {
  std::string odom, cmd_vel, gas;
};
Ros2RobotTopics Ros2TopicsOf(const config::Agent& ag, int id);

}  // namespace coplan
