// What every coplan process shares: its command line (scenario, overrides, transport, mode,
// schedule), the loaded scenario, the participant, the step clock, and wire conversions.
#pragma once
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "coplan/layout_config.hpp"
#include "coplan/node_cli.hpp"
#include "coplan/scenario.hpp"
#include "coplan/scenario_defaults.hpp"
#include "coplan/step_budget.hpp"
#include "coplan/transport.hpp"

namespace coplan {

struct NodeArgs {
  std::string config;
  std::vector<std::string> overrides;
  TransportCli transport;
  std::string mode;         // overrides runtime.mode when set
  long long start_ns = 0;   // realtime: wall-clock time of step 0 (ns since the Unix epoch); 0 = now + 1 s
  std::string truth_file;   // the mission's simulated truth, written once by coplan-launch (truth_file.hpp)
  std::string hops_out;     // --hops-out FILE: the step events' wall-clock stamps (HopLog)
  std::string health_file;  // --health-file FILE: the process's phase (HealthFile)
  int watchers = 0;         // --watchers N: readers that watch the mission (coplan-launch --foxglove, --record)
};

void AddNodeOptions(CLI::App& app, NodeArgs* a);
// --truth-file, for the processes that sample the truth (agents, mapper).
void AddTruthFileOption(CLI::App& app, NodeArgs* a);

// Throws InputError naming --formation when the scenario has no such formation.
void CheckFormation(const MissionLayout& lo, int formation);
// Agent `id`'s formation and slot; throws InputError naming --id when the scenario has no such agent.
AgentRef AgentSlot(const MissionLayout& lo, int id);

// The participant name of a role's process ("coplan-agent-2", "coplan-fusion-0", "coplan-mapper"):
// its DDS Security identity too (make-pki.sh names them the same way).
std::string ParticipantName(const std::string& role, int index);

// Samples with positions farther than this (or than twice the widest formation) outside the
// domain are refused on reception (inbound.hpp).
constexpr double kInboundMarginM = 1.0;
// Realtime: a sample's step may be this far (in seconds of schedule, at least the window's
// `behind` steps) beyond the clock's: the robots' clocks agree to well within it (NTP: ms).
constexpr double kClockSkewS = 2.0;

// One kind of mission peer a process needs before its first step: what it is (for the message),
// how many are matched now, how many the mission has (at least).
// A writer's need grows by the mission's watchers (NodeArgs::watchers): a lockstep mission that
// is recorded starts only once the recorder reads every topic, so it misses nothing.
struct PeerNeed {
  std::string what;
  std::function<int()> matched;
  int need;
  bool writer = false;
};
template <class Endpoint>
PeerNeed Need(const std::string& what, Endpoint& e, int n) {
  return {what, [&e] { return e.Matched(); }, n};
}
template <class T>
PeerNeed Need(const std::string& what, Writer<T>& w, int n) {
  return {what, [&w] { return w.Matched(); }, n, true};
}

// --hops-out: wall-clock stamps (ns since the Unix epoch, one host's clock) of a process's step
// events, e.g. "meas_out" when an agent wrote Measurement(k): joined across processes by
// bench/latency_hops.py into the measurement -> waypoint path's hops. Marking is a push into a
// reserved vector; the CSV (step,event,t_ns) is written when the log is destroyed.
class HopLog {
 public:
  explicit HopLog(std::string path, int steps);
  ~HopLog();
  HopLog(const HopLog&) = delete;
  HopLog& operator=(const HopLog&) = delete;
  void Mark(int step, const char* event) {
    if (!path_.empty()) events_.push_back({step, event, std::chrono::system_clock::now().time_since_epoch().count()});
  }

 private:
  struct Event {
    int step;
    const char* event;  // a string literal
    long long ns;
  };
  std::string path_;
  std::vector<Event> events_;
};

// The process was asked to stop (SIGTERM or SIGINT) during its mission.
class Stopped : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// RunMain (process.hpp) for a process with a Node: an error raised while a stop was requested
// (a wait cut short, Stopped) is the stop's, said as such ("stopped on request: ..."), exit 1.
int RunNodeMain(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

// --health-file: the process's phase, for a container's health check (deploy/container/
// healthcheck.sh): one line "PHASE PID", replaced whole (written beside, then renamed) at each
// change: starting (its scenario read) -> waiting (for the mission's peers) -> mission (its
// loop) -> ended (the process is leaving). Without a path, nothing is written.
class HealthFile {
 public:
  // Writes "starting"; throws InputError naming --health-file when the file cannot be written.
  explicit HealthFile(std::string path);
  ~HealthFile() { Set("ended"); }
  HealthFile(const HealthFile&) = delete;
  HealthFile& operator=(const HealthFile&) = delete;
  // phase: a string literal; a phase already written is not written again (a pointer compare).
  void Set(const char* phase) {
    if (!path_.empty() && phase != phase_) Write(phase);
  }

 private:
  bool Write(const char* phase);
  std::string path_;
  const char* phase_ = nullptr;
  bool warned_ = false;
};

class Node {
 public:
  // sender: the agent id of an agent's process (its writers of the kinds that name their sender
  // go in its partition, qos.hpp); -1 for the other roles. formation: the formation the process
  // serves (an agent's, a fusion's or a planner's): in lockstep its evidence of the mission's step
  // is its formation's agents' statuses, read in their partitions only (so a team's statuses
  // match within formations, not every process with every agent); -1 (the mapper): every agent's;
  // kSendersFormation: the sender agent's.
  static constexpr int kSendersFormation = -2;
  Node(const NodeArgs& a, const std::string& name, int sender = -1, int formation = -1);
  const config::Scenario& scenario() const { return sc_; }
  // The mission's layout; a process maps its own role's options from scenario() (its role's config).
  const MissionLayout& layout() const { return lo_; }
  Participant& dds() { return *p_; }
  // Start-up in any order (lockstep): waits until every need is matched (its peers discovered),
  // so that no process starts its first step, and times out on a silent agent, while others are
  // still booting; throws (exit 1) naming what is missing after runtime.startup_timeout_s.
  // Realtime: returns at once (the schedule is the start; a late process joins at the clock's step).
  void AwaitPeers(const std::string& who, const std::vector<PeerNeed>& needs) const;
  // The step this process is at: samples more than a window before it are refused (inbound.hpp).
  // The first one enters the mission (--health-file). Throws Stopped when SIGTERM or SIGINT came
  // (the Node installs the stop handler, so a container's PID 1 stops too; RunNodeMain exits 1).
  void AtStep(int k) {
    if (!ReachStep(k)) throw Stopped("stopped at step " + std::to_string(k));
  }
  // AtStep without the throw: false (nothing done) when a stop was requested (coplan-mapper,
  // which then writes the outputs of the steps before k).
  bool ReachStep(int k) {
    if (StopRequested().load()) return false;
    p_->AtStep(k);
    EnterMission();
    return true;
  }
  // The process is in its mission loop (--health-file), for a loop without steps (coplan-robot-sim).
  void EnterMission() { health_->Set("mission"); }
  bool realtime() const { return realtime_; }
  // Lockstep: the mission's step as the other agents' statuses show it (StepEvidence, -1 until
  // heard); realtime: -1 (the clock is the evidence). An agent says which it is (SetSelfAgent).
  int MissionEvidence() const { return evidence_ ? evidence_->Step() : -1; }
  void SetSelfAgent(int id) {
    if (evidence_) evidence_->SetSelf(id);
  }
  // runtime.rt_priority in realtime (this process runs at SCHED_FIFO there), else 0.
  int rt_priority() const { return rt_priority_; }
  int steps() const { return lo_.steps; }
  // Realtime schedule: wall-clock instant of step k at phase (0 = start of the step, 1 = next).
  std::chrono::system_clock::time_point At(int k, double phase) const;
  void SleepUntil(int k, double phase) const { std::this_thread::sleep_until(At(k, phase)); }
  // Realtime: the step whose start is the next one after now.
  int NextStep() const;
  // Stamp of step k: its simulated time in lockstep, the schedule in realtime (ns).
  long long Stamp(int k) const;
  // How long to wait for the input of step k: until the phase deadline (realtime) or the
  // runtime.step_timeout_s (lockstep).
  std::chrono::milliseconds WaitFor(int k, double phase) const;
  std::chrono::milliseconds agent_timeout() const;
  // Lockstep: step 1's inputs (the first waypoint, the readings taken at it) come only once every
  // process of the mission is past its start-up wait, so a wait for them is at least this long
  // (runtime.startup_timeout_s), not an agent or step timeout: a process that starts seconds after
  // the others is not taken for a silent agent or a missing planner.
  std::chrono::milliseconds FirstLoopWait(std::chrono::milliseconds wait) const;
  // A formation's estimate or parameters for step k. In consensus mode, once they have been
  // heard, they get step_budget::TakeoverTimeouts agent timeouts, and a missing one is skipped
  // and counted, not fatal. Otherwise: the phase deadline (realtime) or the step timeout (lockstep).
  std::chrono::milliseconds FormationInputWait(int k, double phase, bool heard) const;
  bool MissingFormationInputIsFatal() const { return !realtime_ && !lo_.consensus; }
  // Stamps a step event for --hops-out (nothing without it).
  void Mark(int k, const char* event) { hops_->Mark(k, event); }

 private:
  std::unique_ptr<HopLog> hops_;
  std::unique_ptr<HealthFile> health_;
  config::Scenario sc_;
  MissionLayout lo_;
  int takeover_timeouts_ = 0;  // step_budget::TakeoverTimeouts of the mission's graph
  bool realtime_ = false;
  int watchers_ = 0;  // NodeArgs::watchers
  int rt_priority_ = 0;
  double period_s_ = 1.0;
  std::chrono::system_clock::time_point epoch_;
  std::unique_ptr<Participant> p_;
  std::shared_ptr<StepEvidence> evidence_;                      // lockstep
  std::unique_ptr<Reader<wire::AgentStatus>> evidence_reader_;  // lockstep: what evidence_ hears
};

}  // namespace coplan
