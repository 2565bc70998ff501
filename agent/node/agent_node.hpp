#pragma once
#include "coplan/node.hpp"

namespace coplan {
// Runs agent `id` (global id, formations counted in order); rejoin = take up a running mission.
// latency_out: if set, writes the Measurement(k) -> Waypoint(k+1) latency (p50, p99, max, in ms,
// from this agent's write to the waypoint's arrival) there as JSON.
// share_out (consensus mode): writes this agent's share's final theta-hat there as JSON.
int RunAgent(const NodeArgs& a, int id, bool rejoin, const std::string& latency_out = "",
             const std::string& share_out = "");
// Bring-up check of a robot's sensor without a mission (no DDS): takes `readings` readings from
// agent.sensor (k30) and prints each, or why there was none; fails when none came.
int ProbeAgentSensor(const NodeArgs& a, int id, int readings);
}  // namespace coplan
