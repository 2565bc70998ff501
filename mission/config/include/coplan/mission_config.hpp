// The whole mission from a scenario: every role's options composed (LoopOptions) and every
// role's checks with the checks across roles, as the launcher (before it starts anything) and
// coplan-sim make them.
#pragma once
#include <string>
#include <vector>

#include "coplan/field_config.hpp"
#include "coplan/layout_config.hpp"
#include "coplan/mission.hpp"
#include "coplan/scenario.hpp"
#include "coplan/scenario_defaults.hpp"

namespace coplan {

// Every role's checks; throws ConfigError("key: reason").
void ValidateScenario(const config::Scenario& s);
// Load + overrides + validation in one call (what the launcher and coplan-sim do at start-up).
config::Scenario LoadScenario(const std::string& path, const std::vector<std::string>& overrides);
// The cores' options (the scenario must be valid).
LoopOptions ToLoopOptions(const config::Scenario& s);

}  // namespace coplan
