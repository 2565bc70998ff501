#include "launcher.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sched.h>
#include <set>
#include <signal.h>
#include <sstream>
#include <thread>
#include <unistd.h>

#include <arpa/inet.h>
#include <nlohmann/json.hpp>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include "coplan/realtime_sched.hpp"
#include "coplan/truth_file.hpp"

#include "robots.hpp"

namespace coplan {
namespace {

std::atomic<int> g_signal{0};
void OnSignal(int s) { g_signal = s; }

struct Child {
  std::string role;  // agent, fusion, mapper, planner, robot-sim
  int index = 0;     // agent id or formation
  pid_t pid = -1;
  bool done = false;
  int status = 0;
  bool killed_by_us = false;
  struct rusage usage {};  // what it used, from wait4 (processes.json)
};

// The step after the last one in DIR/trace.csv (-1 when it has no row): where a run stopped.
int StepAfterTrace(const std::string& dir) {
  std::ifstream f(dir + "/trace.csv");
  std::string line, last;
  std::getline(f, line);  // header
  while (std::getline(f, line))
    if (!line.empty() && line.find(',') != std::string::npos) last = line;
  if (last.empty()) return -1;
  try {
    return std::stoi(last.substr(0, last.find(','))) + 1;
  } catch (const std::exception&) {
    return -1;
  }
}

// A run that did not complete says why in DIR/summary.json: the mapper's partial summary gets the
// cause and the failed process; when the mapper wrote none (it was the one that died), a summary
// of the cause alone, stopped at the step after the trace's last row.
void RecordCause(const std::string& dir, const std::string& process, const std::string& cause) {
  const std::string path = dir + "/summary.json";
  nlohmann::json j = nlohmann::json::object();
  {
    std::ifstream in(path);
    if (in) {
      try {
        j = nlohmann::json::parse(in);
      } catch (const nlohmann::json::exception&) {
        j = nlohmann::json::object();  // a summary cut mid-write: replaced by the cause
      }
    }
  }
  if (!j.is_object()) j = nlohmann::json::object();
  j["complete"] = false;
  j["cause"] = cause;
  if (!process.empty()) j["failed_process"] = process;
  if (!j.contains("interrupted_at_step")) {
    const int at = StepAfterTrace(dir);
    j["interrupted_at_step"] = at >= 0 ? nlohmann::json(at) : nlohmann::json(nullptr);
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) {
      std::cerr << "coplan-launch: cannot write " << path << "\n";
      return;
    }
  }
  std::filesystem::rename(tmp, path);
  std::cerr << "coplan-launch: " << path << " records the cause: " << cause << "\n";
}

std::string SelfDir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find the coplan binaries (readlink /proc/self/exe)");
  buf[n] = 0;
  return std::filesystem::path(buf).parent_path().string();
}

// netns_fd >= 0: the child joins that network namespace before exec.
pid_t Spawn(const std::vector<std::string>& argv, int netns_fd = -1) {
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // never outlive the launcher
    if (getppid() != parent) _exit(1);
    if (netns_fd >= 0 && setns(netns_fd, CLONE_NEWNET) != 0) {
      std::fprintf(stderr, "coplan-launch: cannot join the network namespace for %s: %s\n", argv[0].c_str(),
                   std::strerror(errno));
      _exit(127);
    }
    signal(SIGINT, SIG_IGN);  // the launcher forwards signals itself
    std::vector<char*> args;
    for (const auto& s : argv) args.push_back(const_cast<char*>(s.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "coplan-launch: cannot run %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  return pid;
}

// s is one whole number (std::stod's syntax, nothing after it).
bool ParseNumber(const std::string& s, double* v) {
  try {
    size_t used = 0;
    *v = std::stod(s, &used);
    return used == s.size();
  } catch (const std::exception&) {
    return false;
  }
}

bool ParseAt(const std::string& s, int* id, int* step) {
  const size_t at = s.find('@');
  if (at == std::string::npos) return false;
  try {
    *id = std::stoi(s.substr(0, at));
    *step = std::stoi(s.substr(at + 1));
  } catch (...) {
    return false;
  }
  return *id >= 0 && *step >= 0;
}

std::string Describe(const Child& c) {
  return "coplan-" + c.role + (c.role == "mapper" ? "" : " " + std::to_string(c.index));
}

// The pseudo-terminal an agent's robot serves its K30 at (--robots k30-pty).
std::string PtyPath(const std::string& out, int agent) { return out + "/k30_agent_" + std::to_string(agent) + ".pty"; }

std::string HostKey(const std::string& role, int index) { return role + " " + std::to_string(index); }

// When to start each of n processes: in order and at once, or (spec "SEED:MAX_S", fault
// injection for start-up in any order) shuffled, each at a random delay in [0, MAX_S] s.
std::vector<std::pair<size_t, std::chrono::steady_clock::time_point>> StartOrder(const std::string& spec, size_t n) {
  const auto now = std::chrono::steady_clock::now();
  std::vector<std::pair<size_t, std::chrono::steady_clock::time_point>> order;
  for (size_t i = 0; i < n; ++i) order.push_back({i, now});
  if (spec.empty()) return order;
  const size_t colon = spec.find(':');
  double seed = -1, max_s = -1;
  const bool ok = colon != std::string::npos && ParseNumber(spec.substr(0, colon), &seed) && seed >= 0 &&
                  seed <= 4294967295.0 && seed == std::floor(seed) && ParseNumber(spec.substr(colon + 1), &max_s) &&
                  max_s >= 0 && max_s <= 600;
  if (!ok)
    throw InputError("--start-shuffle '" + spec +
                     "': expected SEED:MAX_S, a seed in 0..2^32-1 and a delay in [0, 600] s");
  std::mt19937 rng(static_cast<std::mt19937::result_type>(seed));
  std::shuffle(order.begin(), order.end(), rng);
  std::uniform_real_distribution<double> delay(0, max_s);
  for (auto& o : order)
    o.second = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(delay(rng)));
  std::stable_sort(order.begin(), order.end(), [](const auto& x, const auto& y) { return x.second < y.second; });
  return order;
}

}  // namespace

std::map<std::string, Host> ReadHosts(const std::string& path, const std::vector<std::string>& needed) {
  std::ifstream in(path);
  if (!in) throw InputError("--netns " + path + ": cannot read the file");
  std::map<std::string, Host> hosts;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const std::string where = path + ":" + std::to_string(n) + ": ";
    line = line.substr(0, line.find('#'));
    std::istringstream ss(line);
    std::string role, netns, address, extra;
    int index = -1;
    if (!(ss >> role)) continue;  // blank or comment
    if (!(ss >> index >> netns >> address) || (ss >> extra))
      throw InputError(where + "expected 'ROLE INDEX NETNS ADDRESS', got '" + line + "'");
    if (role != "agent" && role != "fusion" && role != "planner" && role != "mapper" && role != "robot-sim")
      throw InputError(where + "unknown role '" + role + "' (agent, fusion, planner, mapper, robot-sim)");
    if (netns.find('/') != std::string::npos || netns == "." || netns == "..")
      throw InputError(where + "'" + netns + "' is not a network namespace name");
    in_addr a;
    if (inet_pton(AF_INET, address.c_str(), &a) != 1)
      throw InputError(where + "'" + address + "' is not an IPv4 address");
    if (!hosts.emplace(HostKey(role, index), Host{netns, address}).second)
      throw InputError(where + "a second line for " + HostKey(role, index));
  }
  for (const auto& k : needed)
    if (!hosts.count(k)) throw InputError("--netns " + path + ": no line for '" + k + "', a process of this scenario");
  return hosts;
}

namespace {

// Fault injection (--kill-agent, --restart-agent, --stop-agent, --kill-mapper, --kill-planner),
// checked against the scenario.
struct Faults {
  std::map<int, int> kill_at, restart_at;  // agent id -> step
  struct StopAt {
    int step = 0;
    double seconds = 0;
  };
  std::map<int, StopAt> stop_at;       // agent id -> when and how long
  int kill_mapper_at = -1;             // step
  std::map<int, int> kill_planner_at;  // formation -> step
  bool any() const {
    return !kill_at.empty() || !restart_at.empty() || !kill_planner_at.empty() || kill_mapper_at >= 0 ||
           !stop_at.empty();
  }
};

Faults ParseFaults(const LaunchArgs& a, const LoopOptions& lo) {
  const int agents = static_cast<int>(AgentLayout(lo).size());
  Faults f;
  auto agent_at = [&](const std::string& option, const std::string& s, std::map<int, int>* into) {
    int id, step;
    if (!ParseAt(s, &id, &step) || id >= agents)
      throw InputError(option + " " + s + ": expected ID@STEP with a known agent id");
    (*into)[id] = step;
  };
  for (const auto& s : a.kill_agents) agent_at("--kill-agent", s, &f.kill_at);
  for (const auto& s : a.stop_agents) {
    int id = -1;
    Faults::StopAt st;
    const size_t colon = s.rfind(':');
    const bool ok = colon != std::string::npos && ParseAt(s.substr(0, colon), &id, &st.step) && id < agents &&
                    ParseNumber(s.substr(colon + 1), &st.seconds) && st.seconds > 0 && st.seconds <= 3600;
    if (!ok)
      throw InputError("--stop-agent " + s +
                       ": expected ID@STEP:SECONDS with a known agent id and 0 < SECONDS <= 3600");
    f.stop_at[id] = st;
  }
  f.kill_mapper_at = a.kill_mapper;
  for (const auto& s : a.kill_planners) {
    int fo, step;
    if (!ParseAt(s, &fo, &step) || fo >= static_cast<int>(lo.formations.size()))
      throw InputError("--kill-planner " + s + ": expected F@STEP with a known formation");
    if (!lo.consensus)
      throw InputError(
          "--kill-planner " + s +
          ": only in consensus mode (fusion.mode = consensus), where agents fall back to planning locally");
    f.kill_planner_at[fo] = step;
  }
  for (const auto& s : a.restart_agents) agent_at("--restart-agent", s, &f.restart_at);
  return f;
}

// The processes of a scenario, in start order: the mapper; per formation its fusion (central
// mode; in consensus the agents are the fusion) and its planner; the stand-in robots (--robots);
// the agents.
std::vector<Child> Processes(const LoopOptions& lo, const RobotPlan& robots) {
  std::vector<Child> ps;
  ps.push_back({"mapper", 0});
  for (size_t f = 0; f < lo.formations.size(); ++f) {
    if (!lo.consensus) ps.push_back({"fusion", static_cast<int>(f)});
    ps.push_back({"planner", static_cast<int>(f)});
  }
  if (robots.Starts())
    for (int id : robots.agents) ps.push_back({"robot-sim", id});
  for (size_t id = 0; id < AgentLayout(lo).size(); ++id) ps.push_back({"agent", static_cast<int>(id)});
  return ps;
}

// --print-processes: ROLE INDEX FORMATION per process (the mapper serves every formation: "-").
void PrintProcesses(const std::vector<Child>& ps, const LoopOptions& lo) {
  const auto layout = AgentLayout(lo);
  for (const auto& c : ps) {
    const int f = c.role == "agent" || c.role == "robot-sim" ? layout[static_cast<size_t>(c.index)].formation : c.index;
    std::cout << HostKey(c.role, c.index) << " " << (c.role == "mapper" ? "-" : std::to_string(f)) << "\n";
  }
}

// --netns: the hosts file's namespaces, each opened once (checked before anything starts).
std::map<std::string, int> OpenNamespaces(const std::string& file, const std::map<std::string, Host>& hosts) {
  std::map<std::string, int> fds;
  for (const auto& [key, h] : hosts) {
    if (fds.count(h.netns)) continue;
    const std::string p = "/run/netns/" + h.netns;
    const int fd = open(p.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      for (const auto& [name, open_fd] : fds) close(open_fd);
      throw InputError("--netns " + file + ": network namespace '" + h.netns + "' (" + p +
                       "): " + std::strerror(errno));
    }
    fds[h.netns] = fd;
  }
  return fds;
}

// DDS Security: every process's identity checked before anything starts (exit 2 naming the
// file); without it, one warning for all the processes.
void CheckSecurity(const LaunchArgs& a, const std::vector<Child>& ps) {
  if (a.security.empty()) {
    std::cerr << "coplan-launch: warning: DDS Security is off: any participant on the domain can read and write this "
                 "mission's topics (--security DIR)\n";
    setenv("COPLAN_UNAUTHENTICATED_OK", "1", 1);  // the processes do not repeat it
    return;
  }
  // Fast DDS 2.9.1 (Debian 12) initiates the handshake with DH+MODP-2048 and sends its public
  // key as raw bytes; Cyclone DDS 0.10 expects a DER INTEGER there, so a secure pair fails
  // whenever the Fast DDS side initiates (README, "DDS Security").
  if (a.dds == "mixed")
    throw InputError(
        "--security with --dds mixed: a Fast DDS 2.9 participant cannot authenticate with a Cyclone DDS 0.10 one "
        "(their DH key agreement encodings differ); use --dds fast or --dds cyclone");
  for (const auto& c : ps) {
    SecurityOptions so;
    so.dir = std::filesystem::absolute(a.security).lexically_normal().string();
    so.identity = ParticipantName(c.role == "robot-sim" ? "robot" : c.role, c.index);
    const std::string why = SecurityProblem(so);
    if (!why.empty()) throw InputError("--security " + a.security + ": " + why);
  }
}

// Starts the processes, injects the faults asked for, reaps them, and stops the run on the
// first failure of a process the mission cannot do without.
class Launcher {
 public:
  Launcher(const LaunchArgs& a, const std::vector<std::string>& sets, const config::Scenario& sc, const LoopOptions& lo,
           Faults faults, RobotPlan robots, std::map<std::string, Host> hosts, std::map<std::string, int> netns_fds);
  ~Launcher();
  int Run();

 private:
  std::vector<std::string> Command(const std::string& role, int index, bool rejoin) const;
  void StartAll();
  void InjectFaults();
  void ResumeStopped();
  void KillChild(const std::string& role, int index, int step);
  void SignalAll(int sig);
  void StopRun(int sig, std::chrono::seconds grace);
  // Reaps what exited; true when every process is done.
  bool Reap();
  void OnExit(Child& c);
  int Finish() const;
  void WriteProcesses() const;

  const LaunchArgs& a_;
  const std::vector<std::string> sets_;
  const LoopOptions& lo_;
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
constexpr std::chrono::milliseconds kFaultPollPeriod{
    2};                                       // while a fault waits for its step: a few lockstep steps at most
constexpr std::chrono::seconds kPtyWait{10};  // --robots k30-pty: a robot's pty appearing (it takes milliseconds)
constexpr double kRobotStillM = 1e-3;         // a stationary tolerance below a millimetre: no robot holds still to it

Launcher::Launcher(const LaunchArgs& a, const std::vector<std::string>& sets, const config::Scenario& sc,
                   const LoopOptions& lo, Faults faults, RobotPlan robots, std::map<std::string, Host> hosts,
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
      children_(Processes(lo, robots_)) {}

Launcher::~Launcher() {
  for (const auto& [name, fd] : netns_fds_) close(fd);
}

std::vector<std::string> Launcher::Command(const std::string& role, int index, bool rejoin) const {
  // A robot talks to its agent: the agent's vendor.
  const bool agent_side = role == "agent" || role == "robot-sim";
  std::vector<std::string> v = {
      bin_ + "/coplan-" + role, "--config", a_.config, "--dds", agent_side ? agent_vendor_ : core_vendor_, "--domain",
      std::to_string(a_.domain)};
  if (!a_.security.empty()) v.insert(v.end(), {"--security", a_.security});
  if (role == "agent" && robots_.On(index))  // before the user's --set, which win
    for (const auto& s : AgentRobotSets(robots_, PtyPath(a_.out, index), lo_.ts_s / rate_, k30_baseline_ppm_))
      v.insert(v.end(), {"--set", s});
  for (const auto& s : sets_) v.insert(v.end(), {"--set", s});
  if (realtime_) v.insert(v.end(), {"--start-ns", std::to_string(start_ns_)});
  if (!hosts_.empty()) {  // bind to this host's address; every other host is a unicast discovery peer
    const std::string self = hosts_.at(HostKey(role, index)).address;
    v.insert(v.end(), {"--interface", self});
    std::set<std::string> peers;
    for (const auto& [key, h] : hosts_)
      if (h.address != self) peers.insert(h.address);
    for (const auto& p : peers) v.insert(v.end(), {"--peer", p});
  }
  if (a_.latency)
    v.insert(v.end(), {"--hops-out",
                       a_.out + "/hops_" + role + "_" + std::to_string(index) + (rejoin ? "_rejoined" : "") + ".csv"});
  if (!a_.truth_file.empty() && (agent_side || role == "mapper")) v.insert(v.end(), {"--truth-file", a_.truth_file});
  if (role == "agent") {
    v.insert(v.end(), {"--id", std::to_string(index)});
    if (rejoin) v.push_back("--rejoin");
    if (a_.latency) v.insert(v.end(), {"--latency-out", a_.out + "/latency_agent_" + std::to_string(index) + ".json"});
    if (lo_.consensus) v.insert(v.end(), {"--share-out", a_.out + "/share_agent_" + std::to_string(index) + ".json"});
  } else if (role == "robot-sim") {
    v.insert(v.end(), {"--id", std::to_string(index)});
    if (robots_.kind == "k30-pty") v.insert(v.end(), {"--pty", PtyPath(a_.out, index)});
    if (robots_.k30_faults.count(index))
      for (const auto& f : robots_.k30_faults.at(index)) v.insert(v.end(), {"--k30-fault", f});
  } else if (role == "mapper") {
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
  while (!g_signal && !std::filesystem::exists(path) && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(kPollPeriod);
}

void Launcher::StartAll() {
  auto netns_fd = [&](const Child& c) {
    return hosts_.empty() ? -1 : netns_fds_.at(hosts_.at(HostKey(c.role, c.index)).netns);
  };
  const auto order = StartOrder(a_.start_shuffle, children_.size());
  if (!a_.start_shuffle.empty()) {
    std::string s;
    for (const auto& [i, at] : order)
      s += " " + children_[i].role + " " + std::to_string(children_[i].index) + " +" +
           std::to_string(std::chrono::duration<double>(at - order.front().second).count()).substr(0, 4) + " s;";
    std::cerr << "coplan-launch: start-shuffle:" << s << "\n";
  }
  for (const auto& [i, at] : order) {
    while (!g_signal &&
           std::chrono::steady_clock::now() < at)  // the start-up test's delay (none without --start-shuffle)
      std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(at - std::chrono::steady_clock::now(),
                                                                                std::chrono::milliseconds(50)));
    if (children_[i].role == "agent" && robots_.kind == "k30-pty" && robots_.On(children_[i].index))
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
    watch_ = std::make_unique<Participant>(ToTransportOptions(t, "coplan-launch"));
    status_ = watch_->CreateReader<wire::AgentStatus>();
  }
}

void Launcher::KillChild(const std::string& role, int index, int step) {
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
      KillChild("agent", id, step);
      faults_.kill_at.erase(it);
    }
    auto st = faults_.stop_at.find(id);
    if (st != faults_.stop_at.end() && step >= st->second.step) {
      for (auto& c : children_)
        if (c.role == "agent" && c.index == id && !c.done) {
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
    KillChild("mapper", 0, formation_step_[0]);
    faults_.kill_mapper_at = -1;
  }
  for (auto it = faults_.kill_planner_at.begin(); it != faults_.kill_planner_at.end();) {
    if (formation_step_[it->first] < it->second) {
      ++it;
      continue;
    }
    KillChild("planner", it->first, formation_step_[it->first]);
    it = faults_.kill_planner_at.erase(it);
  }
  for (auto it = faults_.restart_at.begin(); it != faults_.restart_at.end();) {
    bool dead = false;
    for (auto& c : children_) dead |= c.role == "agent" && c.index == it->first && c.done;
    if (!dead || formation_step_[layout_[it->first].formation] < it->second) {
      ++it;
      continue;
    }
    std::cerr << "coplan-launch: fault injection: restarting agent " << it->first << "\n";
    children_.push_back({"agent", it->first});
    children_.back().pid = Spawn(Command("agent", it->first, true));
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
  if (c.killed_by_us && c.role == "planner") {
    std::cerr << "coplan-launch: " << Describe(c) << " was killed; the agents plan locally\n";
  } else if (c.killed_by_us && c.role == "mapper" && lo_.consensus) {
    std::cerr
        << "coplan-launch: the mapper was killed; the loop goes on (the shares' theta-hat in share_agent_*.json)\n";
  } else if (c.role == "agent" && WIFSIGNALED(st)) {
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
    mapper_done |= c.role == "mapper" && c.done && WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0;
  }
  if (mapper_done && grace_end_ == std::chrono::steady_clock::time_point{})
    grace_end_ = std::chrono::steady_clock::now() + kMapperDoneGrace;
  return all_done;
}

int Launcher::Run() {
  signal(SIGINT, OnSignal);
  signal(SIGTERM, OnSignal);
  const CpuKeepAwake awake(keep_awake_);  // for the mission's whole run, stopped when Run returns
  if (awake.threads() > 0)
    std::cerr << "coplan-launch: keeping " << awake.threads() << " CPUs awake (runtime.keep_awake)\n";
  StartAll();
  for (;;) {
    if (g_signal && !stop_sent_) {
      std::cerr << "coplan-launch: signal " << g_signal << ", stopping every process\n";
      if (cause_.empty())
        cause_ = std::string("coplan-launch received ") + strsignal(g_signal) + " (signal " +
                 std::to_string(g_signal.load()) + ")";
      StopRun(g_signal, kStopGrace);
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
  return Finish();
}

// DIR/processes.json: each process's exit, CPU seconds and peak resident memory (its share of a
// shared truth file's pages included: every process maps the same pages).
void Launcher::WriteProcesses() const {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : children_) {
    const auto secs = [](const timeval& t) {
      return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
    };
    nlohmann::json p = {{"role", c.role}, {"index", c.index}, {"done", c.done}};
    if (c.done) {
      p["exit"] = WIFEXITED(c.status) ? WEXITSTATUS(c.status) : 128 + WTERMSIG(c.status);
      p["cpu_user_s"] = secs(c.usage.ru_utime);
      p["cpu_sys_s"] = secs(c.usage.ru_stime);
      p["max_rss_mib"] = static_cast<double>(c.usage.ru_maxrss) / 1024.0;
    }
    list.push_back(p);
  }
  std::ofstream(a_.out + "/processes.json")
      << nlohmann::json{{"processes", list}, {"truth", a_.truth_file.empty() ? "each" : "shared"}}.dump(1) << "\n";
}

int Launcher::Finish() const {
  WriteProcesses();
  if (failed_) {
    if (!cause_.empty()) RecordCause(a_.out, failed_process_, cause_);
    return kExitRuntime;
  }
  bool mapper_killed = false;
  for (const auto& c : children_) mapper_killed |= c.role == "mapper" && c.killed_by_us;
  if (mapper_killed)
    std::cerr << "coplan-launch: done; the mapper was killed, so no summary: the shares' theta-hat is in " << a_.out
              << "/share_agent_*.json\n";
  else
    std::cerr << "coplan-launch: done; outputs in " << a_.out << "/ (trace.csv, summary.json, map.nc"
              << (a_.no_figures ? "" : ", fig_*.png") << ")\n";
  return kExitOk;
}

}  // namespace

namespace {
// The mission's simulated truth, simulated once into a temporary file (truth_file.hpp) that every
// agent and the mapper map, removed with this object. Nothing for a truth that is not simulated
// (a recording, an analytic puff, a NetCDF grid: reading those costs little).
class SharedTruth {
 public:
  SharedTruth(const config::Scenario& sc, bool wanted) {
    if (!wanted || sc.field().kind() != "pde") return;
    const int steps = sc.time().steps();
    const std::filesystem::path tmp = std::filesystem::temp_directory_path();
    RemoveOrphans(tmp);
    std::string tmpl = (tmp / ("coplan-truth-" + std::to_string(getpid()) + "-XXXXXX")).string();
    if (mkdtemp(tmpl.data()) == nullptr)
      throw std::runtime_error("coplan-launch: cannot create a directory for the shared truth in " + tmpl);
    dir_ = tmpl;
    path_ = dir_ + "/truth.bin";
    const auto t0 = std::chrono::steady_clock::now();
    // Catmull-Rom in time reads two snapshots past a sample's; the processes simulate on past the
    // file if a run goes beyond it (same bits). SIGINT / SIGTERM stop the writing (then nothing
    // was started and the directory goes: a constructor that throws runs no destructor).
    try {
      WriteTruthFile(sc, steps + 3, path_, [] { return g_signal != 0; });
    } catch (...) {
      Remove();
      throw;
    }
    std::cerr << "coplan-launch: truth simulated once (" << steps + 3 << " snapshots, "
              << std::filesystem::file_size(path_) / (1 << 20) << " MiB, "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s) in " << path_
              << "\n";
  }
  ~SharedTruth() { Remove(); }
  SharedTruth(const SharedTruth&) = delete;
  SharedTruth& operator=(const SharedTruth&) = delete;
  const std::string& path() const { return path_; }

 private:
  void Remove() {
    std::error_code ignored;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ignored);
  }
  // A launcher killed by SIGKILL leaves its directory: coplan-truth-<pid>-*, removed by the next
  // launch once no coplan-launch of that pid runs.
  static void RemoveOrphans(const std::filesystem::path& tmp) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(tmp, ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("coplan-truth-", 0) != 0) continue;
      const std::string pid = name.substr(13, name.find('-', 13) - 13);
      if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
      std::ifstream comm("/proc/" + pid + "/comm");
      std::string running;
      if (comm >> running && running == "coplan-launch") continue;  // a launch under way
      std::filesystem::remove_all(e.path(), ec);
    }
  }
  std::string dir_, path_;
};
}  // namespace

int RunLaunch(const LaunchArgs& given) {
  LaunchArgs a = given;
  // Validate the whole scenario once, before anything starts (exit 2 on a bad config).
  std::vector<std::string> sets = a.overrides;
  if (!a.mode.empty()) sets.push_back("runtime.mode=" + a.mode);
  const config::Scenario sc = LoadScenario(a.config, sets);
  const LoopOptions lo = ToLoopOptions(sc);
  Faults faults = ParseFaults(a, lo);
  RobotPlan robots =
      ParseRobots(a.robots, a.k30_faults, static_cast<int>(AgentLayout(lo).size()), sc.runtime().mode() == "realtime");
  const std::vector<Child> processes = Processes(lo, robots);
  if (!robots.kind.empty() && lo.estimator == EstimatorKind::kPaper && lo.rls.stationary_rows_only &&
      lo.rls.stationary_tolerance_m < kRobotStillM)
    std::cerr << "coplan-launch: warning: --robots with the paper's pipeline: its identifier takes rows only where the "
                 "formation held still "
                 "to rls.stationary_tolerance_m = "
              << lo.rls.stationary_tolerance_m
              << " m, which robots never do (D-hat stays at its prior); "
                 "use estimator.kind=ensemble, or set rls.stationary_tolerance_m (docs/BENCHMARKS.md, \"Robots in the "
                 "loop\")\n";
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
  CheckSecurity(a, processes);
  std::filesystem::create_directories(a.out);
  signal(SIGINT, OnSignal);  // a signal while the truth is written: no process started, the file removed
  signal(SIGTERM, OnSignal);
  const SharedTruth truth(sc, a.truth == "shared");
  a.truth_file = truth.path();
  Launcher launcher(a, sets, sc, lo, std::move(faults), std::move(robots), std::move(hosts), std::move(netns_fds));
  return launcher.Run();
}

}  // namespace coplan
