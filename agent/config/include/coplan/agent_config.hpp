// The agent role's options from a scenario (sensor.*, agent.*): the simulated sensor and where
// the agent's readings, pose and motion come from.
#pragma once
#include "coplan/sensor.hpp"

#include "scenario.pb.h"

namespace coplan {

// Throws ConfigError naming the key when the role's keys are not consistent (ValidateAgentKeys).
SensorOptions SensorOptionsFor(const config::Scenario& s);
void ValidateAgentKeys(const config::Scenario& s);

}  // namespace coplan
