// What a process accepts from the domain: every sample read is checked against the mission's
// bounds before any code sees it, so a malformed or foreign sample can neither index past an
// array nor be taken for another agent's. The check is structural (ids, steps, sizes, the
// positions and counters used as such); numbers inside a well-formed sample (a NaN reading, a
// NaN estimate marked invalid) are the cores' to gate, and they count what they reject.
#pragma once
#include <algorithm>
#include <atomic>
#include <mutex>
#include <string>
#include <vector>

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
// was stopped and sends what the mission has left behind. A sample more than `ahead` steps beyond
// the mission's step is from the future. The mission's step: in realtime the clock's; in lockstep
// (no clock) what the agents' statuses show (StepEvidence); never less than the receiver's own
// step, nor than 0 (a sample that comes before the mission starts is held to the same rule).
struct StepWindow {
  int behind = 16;  // > the fusion's 8 steps of conflicting-reading history and a formation's waypoint lead (1)
  int ahead = -1;   // < 0: no ahead side
};
// Lockstep's ahead side: a process is at most one step behind the samples of its loop (a
// waypoint of k + 1 while at k, a reading of k + 1 before the fusion took up k + 1); 4 leaves
// room for a status that comes after the sample it goes with.
constexpr int kLockstepAhead = 4;
// The window applies to every topic but AgentStatus: an agent's latest state, not a step's datum
// (a stopped agent's "rejoining" announcement carries the step it got to, which may be far
// behind the mission; it is what makes the fusion wait for it again), and the robot stack's
// SensorReading and Pose, which have no step (their stamps are checked by the agent's
// staleness rule, sample_align.hpp).
bool Windowed(wire::TopicKind k);
// current: the receiver's step (< 0: not started, e.g. a restarted agent before it rejoins);
// mission_step: the mission's step by the clock or the evidence (< 0: none yet). Empty when
// admissible.
std::string WhyOutsideWindow(int step, int current, int mission_step, const StepWindow& w);

// The mission's step as the agents' statuses show it, for lockstep: the highest step at which at
// least two agents other than the receiver stand (the one other's, when only one exists), so one
// forged status cannot move it on. A stopped process that resumes finds the mission where the
// others are; four rogue waypoints for step 570 find it where it is. Thread-safe.
class StepEvidence {
 public:
  explicit StepEvidence(int agents) : latest_(static_cast<size_t>(std::max(agents, 0)), -1) {}
  void SetSelf(int agent);            // the receiver's own agent id (not evidence of the mission)
  void Heard(int agent, int step);    // an agent's latest status (ids outside 0..agents-1 ignored)
  int Step() const { return step_; }  // -1 until two agents (or the one other) were heard

 private:
  void Update();  // with m_ held
  std::mutex m_;
  std::vector<int> latest_;
  int self_ = -1;
  std::atomic<int> step_{-1};
};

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
