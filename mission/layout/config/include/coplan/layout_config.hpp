// The mission's layout from a scenario, and the checks every process of the mission makes
// whatever its role: the clock, the field, the model's terms, the formations, the fusion mode
// and its graph, the runtime. A process adds its own role's (its role's config folder); the
// launcher and coplan-sim check every role's at once (mission_config.hpp).
#pragma once
#include "coplan/mission_layout.hpp"

#include "scenario.pb.h"

namespace coplan {

// The scenario's layout (the scenario must have passed ValidateLayoutKeys).
MissionLayout ToMissionLayout(const config::Scenario& s);
// Throws ConfigError naming the key.
void ValidateLayoutKeys(const config::Scenario& s);
// The scenario file with its overrides, checked by the schema and ValidateLayoutKeys (what a
// process of one role loads: its own role's keys are checked where they are mapped).
config::Scenario LoadMissionScenario(const std::string& path, const std::vector<std::string>& overrides);

}  // namespace coplan
