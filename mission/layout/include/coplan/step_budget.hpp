// The timing policy of a mission's processes, in one table: when each role's input of step k
// is due in real time (a phase of the step period: 0 = the step's start, 1 = the next step's),
// and how many agent timeouts (runtime.agent_timeout_s) each lockstep wait for a silent peer
// gets. Node::WaitFor(k, phase) turns a phase into a wait; the role nodes read the figures here.
//
// The pipeline of a step, and so the order the phases must keep:
//   agents measure (0) -> fusion has the readings (kReadingsDue) -> mapper has the estimates,
//   parameters and readings (kEstimatesDue) -> planner has the estimate and the probe
//   (kProbesDue) -> agents have their next waypoint (kWaypointDue, the next step's start).
#pragma once
#include <cstddef>

namespace coplan::step_budget {

constexpr double kReadingsDue = 0.35;  // coplan-fusion: the formation's Measurements
constexpr double kEstimatesDue = 0.6;  // coplan-mapper: CenterEstimate, Parameters (and Measurements)
constexpr double kProbesDue = 0.85;    // coplan-planner: CenterEstimate and MapProbe
constexpr double kWaypointDue = 1.0;   // coplan-agent: the Waypoint of the next step
// The replicated ensemble (no fusion, mapper or planner): every agent's Measurements, then the
// replica's pipeline (about 1 ms) and the move; what is not there by then is missed and counted.
constexpr double kReplicaReadingsDue = 0.7;

// Consensus mode in real time: the agents' exchanges (kConsensusPhases phases of L iterations)
// replace the fusion, so they share its part of the step, ending at kConsensusDue. Each exchange
// gets an equal share of what is left when it starts (ConsensusExchangeShare: the first 1/(3L) of
// the whole; one that finishes early leaves its time to the rest). A neighbour's message that
// misses its exchange's deadline is left out of that exchange (the share mixes without it),
// counted, not waited for. A neighbour that misses every exchange of a whole step in a row is
// lost (the share's degree drops, the take-over rule applies); heard again, it is back.
constexpr double kConsensusDue = kReadingsDue;
constexpr int kConsensusPhases = 3;
// The part of the time left that exchange n (0-based) of count gets.
constexpr double ConsensusExchangeShare(int n, int count) { return 1.0 / (count - n); }

// Lockstep, consensus mode, in agent timeouts (max_degree: the consensus graph's largest degree,
// MaxConsensusDegree):
// - a consensus neighbour's message once heard: each of its own neighbours may be waited out
//   first, one timeout each, and then its own;
constexpr int NeighbourTimeouts(std::size_t max_degree) { return static_cast<int>(max_degree) + 1; }
// - a formation's estimate once heard (the mapper, the planner): its publishing agent can die
//   between its exchange and its publication; the next slot takes over a step later, after
//   waiting out its lost neighbour for up to NeighbourTimeouts: one timeout more than that;
constexpr int TakeoverTimeouts(std::size_t max_degree) { return NeighbourTimeouts(max_degree) + 1; }
// - an agent's waypoint once its planner was heard: the planner may itself wait out a silent
//   mapper for one timeout;
constexpr int kPlannerTimeouts = 2;
// - the planner's probe once the mapper was heard.
constexpr int kMapperTimeouts = 1;
// - an agent's reading in a replicated mission once heard: that agent may itself be waiting out
//   a silent agent (one timeout for all of them) before it measures the step.
constexpr int kReplicaTimeouts = 2;

}  // namespace coplan::step_budget
