// The planner role's options from a scenario (planner.*, the formations, the agents' speed): the
// motion law and the formation controller, as coplan-planner, an agent planning locally and
// coplan-sim run them.
#pragma once
#include "coplan/planner.hpp"

#include "scenario.pb.h"

namespace coplan {

// Throws ConfigError naming the key when the role's keys are not consistent (ValidatePlannerKeys).
PlannerOptions PlannerOptionsFor(const config::Scenario& s);
void ValidatePlannerKeys(const config::Scenario& s);

}  // namespace coplan
