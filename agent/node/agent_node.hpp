#pragma once
#include "coplan/node.hpp"

namespace coplan {
// What an agent writes, each when set:
struct AgentOutputs {
  // The Measurement(k) -> Waypoint(k+1) latency (p50, p99, max, in ms, from this agent's write
  // to the waypoint's arrival) as JSON.
  std::string latency;
  // Consensus mode: this agent's share's final theta-hat as JSON; replicated: its replica's
  // theta-hat, its std and the replica's counters.
  std::string share;
  // Replicated: the replica's trace.csv, summary.json and map.nc (and figures when asked).
  std::string replica_dir;
  bool figures = false;
};
// Runs agent `id` (global id, formations counted in order); rejoin = take up a running mission.
int RunAgent(const NodeArgs& a, int id, bool rejoin, const AgentOutputs& out = {});
// Bring-up check of a robot's sensor without a mission (no DDS): takes `readings` readings from
// agent.sensor (k30) and prints each, or why there was none; fails when none came.
int ProbeAgentSensor(const NodeArgs& a, int id, int readings);
}  // namespace coplan
