// What a process accepts from the domain: every sample read is checked against the mission's
// bounds before any code sees it, so a malformed or foreign sample can neither index past an
// array nor be taken for another agent's. The check is structural (ids, steps, sizes, the
// positions and counters used as such); numbers inside a well-formed sample (a NaN reading, a
// NaN estimate marked invalid) are the cores' to gate, and they count what they reject.
#pragma once
#include <string>

#include "coplan/messages.hpp"

namespace coplan {

struct InboundBounds {
  int agents = 0;             // agent ids 0..agents-1
  int formations = 0;         // formation ids 0..formations-1
  int steps = 0;              // steps 0..steps (step `steps`: the state after the last step)
  int terms = 0;              // PDE terms of a Parameters sample
  int max_grid_nodes = 1024;  // nodes per axis of a FieldMap
  // Positions (readings, status, waypoints, probes, estimates' centres) inside this box: the
  // domain plus a margin. Default: anywhere finite.
  double x_lo = -1e300, x_hi = 1e300, y_lo = -1e300, y_hi = 1e300;
  double max_abs_reading = 1e12;  // |value| of a valid Measurement (no sensor reads beyond)
  double max_abs_theta = 1e3;     // |theta_i| of Parameters: 1e3 m2/s, m/s or 1/s is no physical field
  bool IsValid(std::string* error) const;
};

// Steps within a window of the receiver's (on top of the mission's 0..steps above). A sample more
// than `behind` steps older than the step the process is at is stale: a replay, or a process that
// was stopped and sends what the mission has left behind. In realtime the clock gives the
// mission's step, and a sample more than `ahead` steps beyond it is from the future. In lockstep
// the mission has no clock (a process that was stopped finds it legitimately far ahead), so it
// has no ahead side.
struct StepWindow {
  int behind = 16;  // > the fusion's 8 steps of conflicting-reading history and a formation's waypoint lead (1)
  int ahead = -1;   // steps beyond the clock's (realtime); < 0: no ahead side
};
// The window applies to every topic but AgentStatus: an agent's latest state, not a step's datum
// (a stopped agent's "rejoining" announcement carries the step it got to, which may be far
// behind the mission; it is what makes the fusion wait for it again), and the robot stack's
// SensorReading and Pose, which have no step (their stamps are checked by the agent's
// staleness rule, sample_align.hpp).
bool Windowed(wire::TopicKind k);
// current: the receiver's step (< 0: not started, e.g. a restarted agent before it rejoins);
// clock_step: the mission's step by the clock (< 0: no clock). Empty when admissible.
std::string WhyOutsideWindow(int step, int current, int clock_step, const StepWindow& w);

// An agent moves only toward a point inside the domain [0, lx] x [0, ly] (a waypoint is admitted
// up to the margin above, for the counts; the planner keeps every formation inside the domain).
// kDomainEdgeTolM absorbs the roundoff of a centre plus a rotated offset (2e-12 m at 10 km).
constexpr double kDomainEdgeTolM = 1e-9;
// The reason of a refusal (a WhyInadmissible or WhyOutsideWindow text) for the counts per reason:
// "stale", "future", or the field named first ("x_m", "theta", "agent_id", "position"...).
std::string RefusalReason(const std::string& why);
// n is 1, 10, 100, ...: which refusals are logged (a flood of foreign samples does not flood the log).
bool IsPowerOfTen(long long n);
bool InsideDomain(double x, double y, double lx, double ly);

// Empty when the sample may be used; else why not, naming the field ("agent_id 7: not in 0..3").
std::string WhyInadmissible(const wire::Measurement& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::AgentStatus& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::CenterEstimate& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::Parameters& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::MapProbe& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::FieldMap& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::Waypoint& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::ConsensusMsg& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::SensorReading& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::Pose& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::MotionGoal& s, const InboundBounds& b);
// A ReplicaDigest's window: at most this many steps.
constexpr int kMaxReplicaWindow = 64;
std::string WhyInadmissible(const wire::ReplicaDigest& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::ReplicaHistory& s, const InboundBounds& b);
// The same for the plain struct of kind k at p.
std::string WhyInadmissible(wire::TopicKind k, const void* p, const InboundBounds& b);

}  // namespace coplan
