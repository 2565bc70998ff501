// The mapper stage's map on the wire (no DDS: the wire structs): what coplan-mapper publishes,
// and every agent of a replicated mission publishes of its replica.
#pragma once
#include <string>

#include "coplan/mapper_stage.hpp"
#include "coplan/messages.hpp"

namespace coplan {

// The stage's current map and its std on its grid, as map `map_id` of step `step`.
wire::FieldMap ToWireMap(const MapperStage& stage, const std::string& units, int map_id, int step, long long stamp_ns);

// After step k of a mission of `steps` steps the stage's map is the map of step k + 1: it is
// published every `every` steps within the mission, and at its last step (steps - 1), whose map
// is map.nc's last frame and the one summary.json scores; never the prediction beyond the
// mission's end. True when it is due.
inline bool MapDue(int k, int steps, int every) {
  const int step = k + 1;
  return (step % every == 0 && step < steps) || step == steps - 1;
}

}  // namespace coplan
