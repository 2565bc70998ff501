#include "launcher.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <signal.h>
#include <thread>
#include <unistd.h>

#include <sys/wait.h>

#include "coplan/figures.hpp"
#include "coplan/mission_config.hpp"
#include "coplan/realtime_sched.hpp"

#include "discovery.hpp"
#include "faults.hpp"
#include "hosts.hpp"
#include "launch_security.hpp"
#include "observers.hpp"
#include "processes.hpp"
#include "records.hpp"
#include "robots.hpp"
#include "shared_truth.hpp"

namespace coplan {
namespace {

// Starts the processes, injects the faults asked for, reaps them, and stops the run on the
// first failure of a process the mission cannot do without.
class Launcher {
 public:
  Launcher(const LaunchArgs& a, const std::vector<std::string>& sets, const config::Scenario& sc,
           const MissionLayout& lo, Faults faults, RobotPlan robots, std::map<std::string, Host> hosts,
           std::map<std::string, int> netns_fds);
  ~Launcher();
  int Run();

 private:
  std::vector<std::string> Command(Role role, int index, bool rejoin) const;
  // The DDS options of a process: its vendor, the domain, security, and on a rehearsal host its
  // interface and every other host as a discovery peer.
  // own: the process's own participant (its index in the discovery topology); else a watcher's on
  // that process's host (the lowest free index, every index probed).
  std::vector<std::string> DdsArgs(Role role, int index, bool own = true) const;
  int NetnsFd(Role role, int index) const;
  void StartAll();
  void InjectFaults();
  void ResumeStopped();
  void KillChild(Role role, int index, int step);
  void SignalAll(int sig);
  void StopRun(int sig, std::chrono::seconds grace);
  // Reaps what exited; true when every process is done.
  bool Reap();
  void OnExit(Child& c);
  int Finish() const;
  // Replicated: the run's outputs are those of the lowest agent whose replica completed.
  int FinishReplicated() const;

  const LaunchArgs& a_;
  const std::vector<std::string> sets_;
  const MissionLayout& lo_;
  const std::vector<AgentRef> layout_;
  const std::string bin_, mode_;
  const bool realtime_;
  const bool keep_awake_;  // runtime.keep_awake (realtime only)
  const double rate_;      // runtime.rate: a step lasts ts_s / rate of the wall clock
  const long long start_ns_;
  const std::string agent_vendor_, core_vendor_;
  Faults faults_;
  const RobotPlan robots_;
  const double k30_baseline_ppm_;  // the stand-in robots' (robot.k30_baseline_ppm)
  std::map<std::string, Host> hosts_;
  std::map<std::string, int> netns_fds_;  // namespace name -> open fd
  std::vector<Child> children_;
  Observers observers_;  // --foxglove, --record: on the mapper's side
  // Fault injection watches the agents' status (on their vendor).
  std::unique_ptr<Participant> watch_;
  std::unique_ptr<Reader<wire::AgentStatus>> status_;
  std::map<int, int> formation_step_;  // highest step any agent of a formation reported
  struct Stopped {
    pid_t pid;
    std::chrono::steady_clock::time_point resume;
  };
  std::vector<Stopped> stopped_;  // agents under SIGSTOP (--stop-agent), continued at `resume`
  bool failed_ = false, stop_sent_ = false;
  std::string failed_process_, cause_;  // the first failure (or the signal) that stopped the run
  std::chrono::steady_clock::time_point grace_end_{};
};

// The processes' step 0 in real time: after discovery.
constexpr std::chrono::seconds kRealtimeStartDelay{4};
// After a stop was sent, and after the mapper finished: how long the others get before SIGKILL.
constexpr std::chrono::seconds kStopGrace{5}, kMapperDoneGrace{15}, kAfterKillGrace{60};
constexpr std::chrono::milliseconds kPollPeriod{20};  // reap / status poll
// While a fault waits for its step: a few lockstep steps at most.
constexpr std::chrono::milliseconds kFaultPollPeriod{2};
constexpr std::chrono::seconds kPtyWait{10};  // --robots k30-pty: a robot's pty appearing (it takes milliseconds)

Launcher::Launcher(const LaunchArgs& a, const std::vector<std::string>& sets, const config::Scenario& sc,
                   const MissionLayout& lo, Faults faults, RobotPlan robots, std::map<std::string, Host> hosts,
                   std::map<std::string, int> netns_fds)
    : a_(a),
      sets_(sets),
      lo_(lo),
      layout_(AgentLayout(lo)),
      bin_(SelfDir()),
      mode_(sc.runtime().mode()),
      realtime_(mode_ == "realtime"),
      keep_awake_(realtime_ && sc.runtime().keep_awake()),
      rate_(sc.runtime().rate()),
      start_ns_(std::chrono::duration_cast<std::chrono::nanoseconds>(
                    (std::chrono::system_clock::now() + kRealtimeStartDelay).time_since_epoch())
                    .count()),
      agent_vendor_(a.dds == "mixed" ? "cyclone" : a.dds),
      core_vendor_(a.dds == "mixed" ? "fast" : a.dds),
      faults_(std::move(faults)),
      robots_(std::move(robots)),
      k30_baseline_ppm_(sc.robot().k30_baseline_ppm()),
      hosts_(std::move(hosts)),
      netns_fds_(std::move(netns_fds)),
      children_(Processes(lo, robots_, a.recorder)),
      observers_(a, realtime_, DdsArgs(WatcherHost(children_).first, WatcherHost(children_).second, false),
                 NetnsFd(WatcherHost(children_).first, WatcherHost(children_).second)) {}

Launcher::~Launcher() {
  for (const auto& [name, fd] : netns_fds_) close(fd);
}

std::vector<std::string> Launcher::DdsArgs(Role role, int index, bool own) const {
  // A robot talks to its agent: the agent's vendor.
  std::vector<std::string> v = {"--dds", AgentSide(role) ? agent_vendor_ : core_vendor_, "--domain",
                                std::to_string(a_.domain)};
  if (!a_.security.empty()) v.insert(v.end(), {"--security", a_.security});
  for (const auto& d : DiscoveryArgs(a_, own ? HostKey(role, index) : "")) v.push_back(d);
  if (!hosts_.empty()) {  // bind to this host's address; every other host is a unicast discovery peer
    const std::string self = hosts_.at(HostKey(role, index)).address;
    v.insert(v.end(), {"--interface", self});
    std::set<std::string> peers;
    for (const auto& [key, h] : hosts_)
      if (h.address != self) peers.insert(h.address);
    for (const auto& p : peers) v.insert(v.end(), {"--peer", p});
  }
  return v;
}

int Launcher::NetnsFd(Role role, int index) const {
  return hosts_.empty() ? -1 : netns_fds_.at(hosts_.at(HostKey(role, index)).netns);
}

std::vector<std::string> Launcher::Command(Role role, int index, bool rejoin) const {
  const bool agent_side = AgentSide(role);
  std::vector<std::string> v = {bin_ + "/coplan-" + RoleName(role), "--config", a_.config};
  const std::vector<std::string> dds = DdsArgs(role, index);
  v.insert(v.end(), dds.begin(), dds.end());
  if (role == Role::kAgent && robots_.On(index))  // before the user's --set, which win
    for (const auto& s : AgentRobotSets(robots_, PtyPath(a_.out, index), lo_.ts_s / rate_, k30_baseline_ppm_))
      v.insert(v.end(), {"--set", s});
  if (role == Role::kRobotSim)
    for (const auto& s : RobotSimSets(robots_, rate_, lo_.ts_s)) v.insert(v.end(), {"--set", s});
  for (const auto& s : sets_) v.insert(v.end(), {"--set", s});
  if (realtime_) v.insert(v.end(), {"--start-ns", std::to_string(start_ns_)});
  if (observers_.count() + a_.watchers > 0)
    v.insert(v.end(), {"--watchers", std::to_string(observers_.count() + a_.watchers)});
  if (a_.latency)
    v.insert(v.end(), {"--hops-out", a_.out + "/hops_" + RoleName(role) + "_" + std::to_string(index) +
                                         (rejoin ? "_rejoined" : "") + ".csv"});
  if (!a_.truth_file.empty() && (agent_side || role == Role::kMapper))
    v.insert(v.end(), {"--truth-file", a_.truth_file});
  if (role == Role::kAgent) {
    v.insert(v.end(), {"--id", std::to_string(index)});
    if (rejoin) v.push_back("--rejoin");
    if (a_.latency) v.insert(v.end(), {"--latency-out", a_.out + "/latency_agent_" + std::to_string(index) + ".json"});
    if (lo_.consensus || lo_.replicated)
      v.insert(v.end(), {"--share-out", a_.out + "/share_agent_" + std::to_string(index) + ".json"});
    if (lo_.replicated) v.insert(v.end(), {"--out", ReplicaDir(a_.out, index), "--no-figures"});
  } else if (role == Role::kRobotSim) {
    for (const auto& x : RobotSimArgs(robots_, a_.out, index)) v.push_back(x);
  } else if (role == Role::kMapper) {
    v.insert(v.end(), {"--out", a_.out});
    if (a_.no_figures) v.push_back("--no-figures");
  } else {
    v.insert(v.end(), {"--formation", std::to_string(index)});
  }
  return v;
}

// An agent opens its K30 at start-up (a device that is not there is a configuration error): its
// robot's pty must exist first. Past kPtyWait the agent starts anyway and names the missing device.
void AwaitPty(const std::string& path) {
  const auto until = std::chrono::steady_clock::now() + kPtyWait;
  while (!LaunchSignal() && !std::filesystem::exists(path) && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(kPollPeriod);
}

void Launcher::StartAll() {
  auto netns_fd = [&](const Child& c) { return NetnsFd(c.role, c.index); };
  const auto order = StartOrder(a_.start_shuffle, children_.size());
  if (!a_.start_shuffle.empty()) {
    std::string s;
    for (const auto& [i, at] : order)
      s += std::string(" ") + RoleName(children_[i].role) + " " + std::to_string(children_[i].index) + " +" +
           std::to_string(std::chrono::duration<double>(at - order.front().second).count()).substr(0, 4) + " s;";
    std::cerr << "coplan-launch: start-shuffle:" << s << "\n";
  }
  for (const auto& [i, at] : order) {
    while (!LaunchSignal() &&
           std::chrono::steady_clock::now() < at)  // the start-up test's delay (none without --start-shuffle)
      std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(at - std::chrono::steady_clock::now(),
                                                                                std::chrono::milliseconds(50)));
    if (children_[i].role == Role::kAgent && robots_.kind == "k30-pty" && robots_.On(children_[i].index))
      AwaitPty(PtyPath(a_.out, children_[i].index));
    children_[i].pid = Spawn(Command(children_[i].role, children_[i].index, false), netns_fd(children_[i]));
  }
  std::cerr << "coplan-launch: " << children_.size() << " processes (" << layout_.size() << " agents, "
            << lo_.formations.size() << " formations" << (hosts_.empty() ? "" : ", one network namespace each")
            << "), dds " << a_.dds << ", " << mode_ << ", outputs in " << a_.out << "\n";
  if (faults_.any()) {
    TransportCli t;
    t.dds = agent_vendor_;
    t.domain = a_.domain;
    t.security = a_.security;
    ApplyDiscovery(a_, &t);
    watch_ = std::make_unique<Participant>(ToTransportOptions(t, "coplan-launch"));
    status_ = watch_->CreateReader<wire::AgentStatus>();
  }
}

void Launcher::KillChild(Role role, int index, int step) {
  for (auto& c : children_)
    if (c.role == role && c.index == index && !c.done) {
      std::cerr << "coplan-launch: fault injection: killing " << Describe(c) << " at step " << step << "\n";
      c.killed_by_us = true;
      kill(c.pid, SIGKILL);
    }
}

void Launcher::InjectFaults() {
  // Every status delivered so far first, then the faults on each agent's newest step: acting on
  // the oldest queued one would kill an agent steps after the step it names when the launcher
  // was scheduled late (a lockstep mission runs 100-200 steps/s).
  wire::AgentStatus s;
  std::map<int, int> newest;  // agent id -> step
  while (status_->Take(&s, std::chrono::milliseconds(0))) {
    formation_step_[s.formation_id] = std::max(formation_step_[s.formation_id], s.step);
    const auto [e, fresh] = newest.emplace(s.agent_id, s.step);
    if (!fresh) e->second = std::max(e->second, s.step);
  }
  for (const auto& [id, step] : newest) {
    auto it = faults_.kill_at.find(id);
    if (it != faults_.kill_at.end() && step >= it->second) {
      KillChild(Role::kAgent, id, step);
      faults_.kill_at.erase(it);
    }
    auto st = faults_.stop_at.find(id);
    if (st != faults_.stop_at.end() && step >= st->second.step) {
      for (auto& c : children_)
        if (c.role == Role::kAgent && c.index == id && !c.done) {
          std::cerr << "coplan-launch: fault injection: stopping " << Describe(c) << " at step " << step << " for "
                    << st->second.seconds << " s\n";
          kill(c.pid, SIGSTOP);
          stopped_.push_back({c.pid, std::chrono::steady_clock::now() +
                                         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                             std::chrono::duration<double>(st->second.seconds))});
        }
      faults_.stop_at.erase(st);
    }
  }
  if (faults_.kill_mapper_at >= 0 && formation_step_[0] >= faults_.kill_mapper_at) {
    KillChild(Role::kMapper, 0, formation_step_[0]);
    faults_.kill_mapper_at = -1;
  }
  for (auto it = faults_.kill_planner_at.begin(); it != faults_.kill_planner_at.end();) {
    if (formation_step_[it->first] < it->second) {
      ++it;
      continue;
    }
    KillChild(Role::kPlanner, it->first, formation_step_[it->first]);
    it = faults_.kill_planner_at.erase(it);
  }
  for (auto it = faults_.restart_at.begin(); it != faults_.restart_at.end();) {
    bool dead = false;
    for (auto& c : children_) dead |= c.role == Role::kAgent && c.index == it->first && c.done;
    if (!dead || formation_step_[layout_[it->first].formation] < it->second) {
      ++it;
      continue;
    }
    std::cerr << "coplan-launch: fault injection: restarting agent " << it->first << "\n";
    children_.push_back({Role::kAgent, it->first});
    children_.back().pid = Spawn(Command(Role::kAgent, it->first, true));
    it = faults_.restart_at.erase(it);
  }
}

void Launcher::ResumeStopped() {
  for (auto it = stopped_.begin(); it != stopped_.end();) {
    if (std::chrono::steady_clock::now() < it->resume && !stop_sent_) {
      ++it;
      continue;
    }
    std::cerr << "coplan-launch: fault injection: continuing pid " << it->pid << "\n";
    kill(it->pid, SIGCONT);
    it = stopped_.erase(it);
  }
}

void Launcher::SignalAll(int sig) {
  for (auto& c : children_)
    if (!c.done && c.pid > 0) kill(c.pid, sig);
}

void Launcher::StopRun(int sig, std::chrono::seconds grace) {
  SignalAll(sig);
  stop_sent_ = true;
  failed_ = true;
  grace_end_ = std::chrono::steady_clock::now() + grace;
}

void Launcher::OnExit(Child& c) {
  const int st = c.status;
  const bool ok = WIFEXITED(st) && WEXITSTATUS(st) == 0;
  if (ok) return;
  if (c.killed_by_us && c.role == Role::kPlanner) {
    std::cerr << "coplan-launch: " << Describe(c) << " was killed; the agents plan locally\n";
  } else if (c.killed_by_us && c.role == Role::kMapper && lo_.replicated) {
    std::cerr << "coplan-launch: the recorder was killed; the agents go on (each writes its replica)\n";
  } else if (c.killed_by_us && c.role == Role::kMapper && lo_.consensus) {
    std::cerr
        << "coplan-launch: the mapper was killed; the loop goes on (the shares' theta-hat in share_agent_*.json)\n";
  } else if (c.role == Role::kAgent && WIFSIGNALED(st)) {
    std::cerr << "coplan-launch: " << Describe(c) << " was killed (signal " << WTERMSIG(st) << "); the others go on\n";
  } else if (!stop_sent_) {
    const std::string how =
        WIFEXITED(st) ? "exit " + std::to_string(WEXITSTATUS(st)) : "signal " + std::to_string(WTERMSIG(st));
    std::cerr << "coplan-launch: " << Describe(c) << " failed (" << how << "); stopping the run\n";
    if (cause_.empty()) {
      failed_process_ = Describe(c);
      cause_ = failed_process_ + (c.killed_by_us ? " killed by fault injection (" : " failed (") + how + ")";
    }
    StopRun(SIGTERM, kStopGrace);
  }
}

bool Launcher::Reap() {
  bool all_done = true, mapper_done = false;
  for (auto& c : children_) {
    if (!c.done) {
      int st = 0;
      if (wait4(c.pid, &st, WNOHANG, &c.usage) == c.pid) {
        c.done = true;
        c.status = st;
        OnExit(c);
      }
    }
    all_done &= c.done;
    mapper_done |= c.role == Role::kMapper && c.done && WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0;
  }
  if (mapper_done && grace_end_ == std::chrono::steady_clock::time_point{})
    grace_end_ = std::chrono::steady_clock::now() + kMapperDoneGrace;
  return all_done;
}

int Launcher::Run() {
  signal(SIGINT, OnLaunchSignal);
  signal(SIGTERM, OnLaunchSignal);
  const CpuKeepAwake awake(keep_awake_);  // for the mission's whole run, stopped when Run returns
  if (awake.threads() > 0)
    std::cerr << "coplan-launch: keeping " << awake.threads() << " CPUs awake (runtime.keep_awake)\n";
  try {
    observers_.Start();
  } catch (const std::runtime_error& e) {
    std::cerr << "coplan-launch: " << e.what() << "; nothing of the mission started\n";
    observers_.Stop();
    return kExitRuntime;
  }
  StartAll();
  for (;;) {
    observers_.Reap();
    if (LaunchSignal() && !stop_sent_) {
      std::cerr << "coplan-launch: signal " << LaunchSignal() << ", stopping every process\n";
      if (cause_.empty())
        cause_ = std::string("coplan-launch received ") + strsignal(LaunchSignal()) + " (signal " +
                 std::to_string(LaunchSignal().load()) + ")";
      StopRun(LaunchSignal(), kStopGrace);
    }
    if (status_) InjectFaults();
    ResumeStopped();
    if (Reap()) break;
    if (grace_end_ != std::chrono::steady_clock::time_point{} && std::chrono::steady_clock::now() > grace_end_) {
      SignalAll(SIGKILL);  // stragglers after the grace period
      grace_end_ = std::chrono::steady_clock::now() + kAfterKillGrace;
    }
    std::this_thread::sleep_for(status_ && faults_.any() ? kFaultPollPeriod : kPollPeriod);
  }
  const bool recorded = observers_.Stop();
  const int rc = Finish();
  return rc == kExitOk && !recorded ? kExitRuntime : rc;
}

int Launcher::Finish() const {
  WriteProcesses(a_.out, children_, !a_.truth_file.empty());
  if (failed_) {
    if (!cause_.empty()) RecordCause(a_.out, failed_process_, cause_);
    return kExitRuntime;
  }
  if (lo_.replicated) return FinishReplicated();
  bool mapper_killed = false;
  for (const auto& c : children_) mapper_killed |= c.role == Role::kMapper && c.killed_by_us;
  if (mapper_killed)
    std::cerr << "coplan-launch: done; the mapper was killed, so no summary: the shares' theta-hat is in " << a_.out
              << "/share_agent_*.json\n";
  else
    std::cerr << "coplan-launch: done; outputs in " << a_.out << "/ (trace.csv, summary.json, map.nc"
              << (a_.no_figures ? "" : ", fig_*.png") << ")\n";
  return kExitOk;
}

int Launcher::FinishReplicated() const {
  std::map<int, bool> completed;  // agent id -> its last process exited 0
  for (const auto& c : children_) {
    if (c.role == Role::kMapper && c.done && WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0) {
      std::cerr << "coplan-launch: done; outputs in " << a_.out << "/ (the recorder's; every agent's in " << a_.out
                << "/agent_*/)\n";
      return kExitOk;
    }
    if (c.role == Role::kAgent) completed[c.index] = c.done && WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0;
  }
  for (const auto& [id, ok] : completed) {
    if (!ok) continue;
    for (const char* f : {"trace.csv", "summary.json", "map.nc"})
      std::filesystem::copy_file(ReplicaDir(a_.out, id) + "/" + f, a_.out + "/" + f,
                                 std::filesystem::copy_options::overwrite_existing);
    if (!a_.no_figures) WriteFigures(a_.out, false);
    std::cerr << "coplan-launch: done; outputs in " << a_.out << "/ (trace.csv, summary.json, map.nc"
              << (a_.no_figures ? "" : ", fig_*.png") << ": agent " << id << "'s replica; every agent's in " << a_.out
              << "/agent_*/)\n";
    return kExitOk;
  }
  std::cerr << "coplan-launch: no agent's replica completed: no outputs\n";
  return kExitRuntime;
}

}  // namespace

int RunLaunch(const LaunchArgs& given) {
  LaunchArgs a = given;
  // Validate the whole scenario once, before anything starts (exit 2 on a bad config).
  std::vector<std::string> sets = a.overrides;
  if (!a.mode.empty()) sets.push_back("runtime.mode=" + a.mode);
  const config::Scenario sc = LoadScenario(a.config, sets);
  const LoopOptions lo = ToLoopOptions(sc);
  Faults faults = ParseFaults(a, lo, sc.runtime().mode() == "realtime");
  RobotPlan robots =
      ParseRobots(a.robots, a.k30_faults, static_cast<int>(AgentLayout(lo).size()), sc.runtime().mode() == "realtime");
  if (a.recorder && !lo.replicated)
    throw InputError(
        "--recorder: only with the replicated ensemble (estimator.kind = ensemble, fusion.mode = "
        "consensus); the mapper runs in every other mission");
  const std::vector<Child> processes = Processes(lo, robots, a.recorder);
  StartOrder(a.start_shuffle, processes.size());  // a bad --start-shuffle exits 2 before the truth is simulated
  if (a.print_processes) {
    PrintProcesses(processes, lo);
    return kExitOk;
  }
  if (a.out.empty()) throw InputError("--out: required (the output directory)");
  std::map<std::string, Host> hosts;
  std::map<std::string, int> netns_fds;
  if (!a.netns_file.empty()) {
    if (faults.any())
      throw InputError(
          "--netns: fault injection (--kill-agent, --restart-agent) needs the launcher on the agents' network");
    std::vector<std::string> needed;
    for (const auto& c : processes) needed.push_back(HostKey(c.role, c.index));
    hosts = ReadHosts(a.netns_file, needed);
    netns_fds = OpenNamespaces(a.netns_file, hosts);
  }
  if (a.security.empty()) a.security = sc.runtime().security();  // --security wins over runtime.security
  CheckNaming(a);
  CheckSecurity(a, processes);
  PlanDiscovery(processes, hosts, lo, &a);
  std::filesystem::create_directories(a.out);
  signal(SIGINT, OnLaunchSignal);  // a signal while the truth is written: no process started, the file removed
  signal(SIGTERM, OnLaunchSignal);
  const SharedTruth truth(sc, a.truth == "shared");
  a.truth_file = truth.path();
  int server_ns = -1;  // the discovery host's namespace
  for (const auto& [key, h] : hosts)
    if (h.address == a.discovery_host) server_ns = netns_fds.at(h.netns);
  const DiscoveryServers servers(a, SelfDir(), server_ns);  // before any client, stopped after the last
  Launcher launcher(a, sets, sc, lo, std::move(faults), std::move(robots), std::move(hosts), std::move(netns_fds));
  return launcher.Run();
}

}  // namespace coplan
