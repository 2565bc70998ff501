// The scenario's truth field (field.*): its options and the field source a run samples.
#pragma once
#include <memory>

#include "coplan/field_source.hpp"

#include "scenario.pb.h"

namespace coplan {

// The simulated truth's options (field.kind = pde).
PdeFieldOptions PdeOptions(const config::Scenario& s);
// The truth of field.kind (a recording, a NetCDF grid, an analytic puff or the simulated PDE).
std::unique_ptr<FieldSource> MakeFieldSource(const config::Scenario& s);
// The field.* keys' consistency (kind and its inputs, the score mask, the simulated truth's
// explicit sub-steps); throws ConfigError naming the key.
void ValidateField(const config::Scenario& s);

}  // namespace coplan
