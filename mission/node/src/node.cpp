#include "coplan/node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "coplan/field_config.hpp"
#include "coplan/realtime_sched.hpp"

namespace coplan {

void AddNodeOptions(CLI::App& app, NodeArgs* a) {
  app.add_option("--config", a->config, "scenario JSON file")->required()->check(CLI::ExistingFile);
  app.add_option("--set", a->overrides, "override a scenario key: dotted.key=value (repeatable)");
  app.add_option("--mode", a->mode, "lockstep or realtime (default: runtime.mode)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--start-ns", a->start_ns, "realtime: wall-clock time of step 0, ns since the Unix epoch");
  AddTransportOptions(app, &a->transport);
  app.add_option("--hops-out", a->hops_out,
                 "write the wall-clock stamps of this process's step events to this CSV (realtime latency breakdown)");
  app.add_option("--health-file", a->health_file,
                 "keep this process's phase (starting, waiting, mission, ended) and pid in this file, for a container "
                 "health check");
  app.add_option("--watchers", a->watchers,
                 "lockstep: every writer of this process also waits for N watchers' readers before the first step "
                 "(coplan-launch --foxglove, --record)")
      ->check(CLI::Range(0, 16));
}

int RunNodeMain(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  return RunMain(app, argc, argv, [&] {
    try {
      return body();
    } catch (const std::exception& e) {
      if (!StopRequested().load()) throw;
      std::cerr << app.get_name() << ": stopped on request (SIGTERM or SIGINT): " << e.what() << "\n";
      return kExitRuntime;
    }
  });
}

HealthFile::HealthFile(std::string path) : path_(std::move(path)) {
  if (!path_.empty() && !Write("starting")) throw InputError("--health-file " + path_ + ": cannot write");
}

bool HealthFile::Write(const char* phase) {
  phase_ = phase;
  const std::string tmp = path_ + ".tmp";
  bool ok = false;
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << phase << ' ' << getpid() << '\n';
    ok = static_cast<bool>(f.flush());
  }
  ok = ok && std::rename(tmp.c_str(), path_.c_str()) == 0;
  if (!ok && !warned_) {
    std::cerr << "--health-file " << path_ << ": cannot write (phase " << phase << ")\n";
    warned_ = true;
  }
  return ok;
}

HopLog::HopLog(std::string path, int steps) : path_(std::move(path)) {
  if (!path_.empty()) events_.reserve(static_cast<size_t>(steps) * 8);
}

HopLog::~HopLog() {
  if (path_.empty()) return;
  std::ofstream f(path_);
  f << "step,event,t_ns\n";
  for (const auto& e : events_) f << e.step << ',' << e.event << ',' << e.ns << '\n';
  if (!f) std::cerr << "--hops-out " << path_ << ": cannot write\n";
}

void AddTruthFileOption(CLI::App& app, NodeArgs* a) {
  app.add_option("--truth-file", a->truth_file,
                 "read the simulated truth's snapshots from this file (coplan-launch writes it once per mission) "
                 "instead of simulating them")
      ->check(CLI::ExistingFile);
}

void CheckFormation(const MissionLayout& lo, int formation) {
  if (formation < 0 || formation >= static_cast<int>(lo.formations.size()))
    throw InputError("--formation " + std::to_string(formation) + ": the scenario has formations 0.." +
                     std::to_string(lo.formations.size() - 1));
}

AgentRef AgentSlot(const MissionLayout& lo, int id) {
  const auto layout = AgentLayout(lo);
  if (id < 0 || id >= static_cast<int>(layout.size()))
    throw InputError("--id " + std::to_string(id) + ": the scenario has agents 0.." +
                     std::to_string(layout.size() - 1));
  return layout[id];
}

std::string ParticipantName(const std::string& role, int index) {
  return "coplan-" + role + (role == "mapper" ? "" : "-" + std::to_string(index));
}

static_assert(kMaxScenarioFormations == kMaxFormations,
              "the scenario's formation limit is the number of Waypoint partitions");

namespace {
// What a sample of this mission may hold (inbound.hpp): its ids, steps and sizes, readings within
// the sensor's range, positions within the domain and a margin.
InboundBounds MissionInbound(const config::Scenario& sc, const MissionLayout& lo) {
  InboundBounds b;
  b.agents = static_cast<int>(AgentLayout(lo).size());
  b.formations = static_cast<int>(lo.formations.size());
  b.steps = lo.steps;
  b.terms = static_cast<int>(lo.terms.size());
  b.max_grid_nodes = kMaxGridNodes;
  // Readings and estimates within the sensor's range: what saturates at S reads at most S, plus
  // its noise below; twice S and ten sigmas leave an estimate's extrapolation room.
  const double saturation = sc.sensor().saturation(), noise = sc.sensor().noise_std();
  if (saturation > 0 && 2 * saturation + 10 * noise < b.max_abs_reading)
    b.max_abs_reading = 2 * saturation + 10 * noise;
  // A simulated sensor of a simulated truth reads at most the truth's bound (the maximum principle)
  // plus its noise: twice it and ten sigmas, as for a saturation.
  // Whichever is smaller (the default saturation, 1e30, clips nothing and bounds nothing).
  const double simulated = SimulatedReadingBound(sc);
  if (simulated > 0 && 2 * simulated + 10 * noise < b.max_abs_reading) b.max_abs_reading = 2 * simulated + 10 * noise;
  // Positions inside the domain plus a margin: twice the widest formation (its agents sit about
  // its centre), at least kInboundMarginM.
  double reach = 0;
  for (const auto& f : lo.formations)
    for (const auto& off : f.offsets) reach = std::max(reach, off.norm());
  const double margin = std::max(kInboundMarginM, 2 * reach);
  b.x_lo = -margin;
  b.y_lo = -margin;
  b.x_hi = sc.domain().lx_m() + margin;
  b.y_hi = sc.domain().ly_m() + margin;
  return b;
}
}  // namespace

Node::Node(const NodeArgs& a, const std::string& name, int sender, int formation) {
  std::vector<std::string> sets = a.overrides;
  if (!a.mode.empty()) sets.push_back("runtime.mode=" + a.mode);
  sc_ = LoadMissionScenario(a.config, sets);
  lo_ = ToMissionLayout(sc_);
  hops_ = std::make_unique<HopLog>(a.hops_out, lo_.steps);
  health_ = std::make_unique<HealthFile>(a.health_file);
  watchers_ = a.watchers;
  realtime_ = sc_.runtime().mode() == "realtime";
  // Before the participant: the middleware's threads inherit the policy (they deliver the samples).
  rt_priority_ = realtime_ ? sc_.runtime().rt_priority() : 0;
  std::string refused;
  if (rt_priority_ > 0 && !SetFifoPriority(rt_priority_, &refused))
    throw InputError("runtime.rt_priority = " + std::to_string(rt_priority_) + ": SCHED_FIFO refused (" + refused +
                     "): it needs root, CAP_SYS_NICE or an rtprio limit (ulimit -r)");
  takeover_timeouts_ = step_budget::TakeoverTimeouts(MaxConsensusDegree(lo_));
  period_s_ = lo_.ts_s / sc_.runtime().rate();
  epoch_ = a.start_ns > 0 ? std::chrono::system_clock::time_point(std::chrono::nanoseconds(a.start_ns))
                          : std::chrono::system_clock::now() + std::chrono::seconds(1);
  TransportCli t = a.transport;
  if (t.security.empty()) t.security = sc_.runtime().security();  // --security wins over runtime.security
  p_ = std::make_unique<Participant>(ToTransportOptions(t, name));
  p_->SetSender(sender);
  InstallStopHandler();  // after the participant (its middleware's start-up), before any wait
  const InboundBounds b = MissionInbound(sc_, lo_);
  p_->SetInbound(b);
  StepWindow w;
  if (realtime_) {
    w.ahead = std::max(w.behind, static_cast<int>(std::ceil(kClockSkewS / period_s_)));
    p_->SetStepWindow(w, [this] { return NextStep() - 1; });  // -1 before the start: step 0's rule
  } else {
    w.ahead = kLockstepAhead;
    evidence_ = std::make_shared<StepEvidence>(b.agents);
    p_->SetStepWindow(w, [e = evidence_] { return e->Step(); });
    if (formation == kSendersFormation) formation = sender >= 0 ? AgentSlot(lo_, sender).formation : -1;
    const std::vector<std::string> from = formation >= 0 && formation < static_cast<int>(lo_.formations.size())
                                              ? AgentPartitionsOf(AgentsOf(lo_, formation))
                                              : std::vector<std::string>{};
    evidence_reader_ = p_->CreateReader<wire::AgentStatus>(
        [e = evidence_](const wire::AgentStatus& s) { e->Heard(s.agent_id, s.step); }, from, 0);
  }
}

std::chrono::system_clock::time_point Node::At(int k, double phase) const {
  return epoch_ + std::chrono::duration_cast<std::chrono::system_clock::duration>(
                      std::chrono::duration<double>((k + phase) * period_s_));
}

int Node::NextStep() const {
  const double s = std::chrono::duration<double>(std::chrono::system_clock::now() - epoch_).count() / period_s_;
  return std::max(0, static_cast<int>(std::floor(s)) + 1);
}

long long Node::Stamp(int k) const {
  if (!realtime_) return static_cast<long long>(std::llround(k * lo_.ts_s * 1e9));
  return std::chrono::duration_cast<std::chrono::nanoseconds>(At(k, 0).time_since_epoch()).count();
}

std::chrono::milliseconds Node::WaitFor(int k, double phase) const {
  if (!realtime_) return std::chrono::milliseconds(static_cast<long long>(1000 * sc_.runtime().step_timeout_s()));
  const auto left = At(k, phase) - std::chrono::system_clock::now();
  return std::max(std::chrono::milliseconds(0), std::chrono::duration_cast<std::chrono::milliseconds>(left));
}

std::chrono::milliseconds Node::FormationInputWait(int k, double phase, bool heard) const {
  if (!realtime_ && lo_.consensus && heard) return takeover_timeouts_ * agent_timeout();
  // Step 0's inputs follow the whole mission's start-up (every other process's discovery).
  return k == 0 ? FirstLoopWait(WaitFor(k, phase)) : WaitFor(k, phase);
}

void Node::AwaitPeers(const std::string& who, const std::vector<PeerNeed>& needs) const {
  if (realtime_) return;
  const double timeout_s = sc_.runtime().startup_timeout_s();
  const auto start = std::chrono::steady_clock::now();
  auto missing = [&] {
    std::string m;
    for (const auto& n : needs) {
      const int have = n.matched(), need = n.need + (n.writer ? watchers_ : 0);
      if (have < need)
        m += (m.empty() ? "" : "; ") + n.what + (n.writer && watchers_ ? " and watchers" : "") + " " +
             std::to_string(have) + " of " + std::to_string(need);
    }
    return m;
  };
  health_->Set("waiting");
  bool said = false;
  constexpr auto kPoll = std::chrono::milliseconds(20);  // discovery poll period
  constexpr double kSayAfterS = 2.0;                     // a slow start is reported once
  for (;;) {
    const std::string m = missing();
    if (m.empty() || StopRequested().load()) {
      if (said && m.empty()) std::cerr << who << ": every peer found; starting\n";
      return;
    }
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (waited > timeout_s)
      throw std::runtime_error("start-up: after " + std::to_string(static_cast<int>(timeout_s)) +
                               " s (runtime.startup_timeout_s) still missing: " + m);
    if (!said && waited > kSayAfterS) {
      std::cerr << who << ": waiting for the mission's processes (" << m << ")\n";
      said = true;
    }
    std::this_thread::sleep_for(kPoll);
  }
}

std::chrono::milliseconds Node::agent_timeout() const {
  return std::chrono::milliseconds(static_cast<long long>(1000 * sc_.runtime().agent_timeout_s()));
}

std::chrono::milliseconds Node::FirstLoopWait(std::chrono::milliseconds wait) const {
  if (realtime_) return wait;
  return std::max(wait, std::chrono::milliseconds(static_cast<long long>(1000 * sc_.runtime().startup_timeout_s())));
}

}  // namespace coplan
