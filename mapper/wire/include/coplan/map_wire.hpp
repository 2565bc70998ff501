// The mapper stage's map on the wire (no DDS: the wire structs): what coplan-mapper publishes,
// and every agent of a replicated mission publishes of its replica.
#pragma once
#include <string>

#include "coplan/mapper_stage.hpp"
#include "coplan/messages.hpp"

namespace coplan {

// The stage's current map and its std on its grid, as map `map_id` of step `step`.
wire::FieldMap ToWireMap(const MapperStage& stage, const std::string& units, int map_id, int step, long long stamp_ns);

}  // namespace coplan
