#include "processes.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <random>
#include <signal.h>
#include <stdexcept>
#include <unistd.h>

#include <sys/prctl.h>

#include "coplan/process.hpp"

namespace coplan {

std::atomic<int>& LaunchSignal() {
  static std::atomic<int> s{0};
  return s;
}

void OnLaunchSignal(int s) { LaunchSignal() = s; }

std::string SelfDir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find the coplan binaries (readlink /proc/self/exe)");
  buf[n] = 0;
  return std::filesystem::path(buf).parent_path().string();
}

// netns_fd >= 0: the child joins that network namespace before exec.
pid_t Spawn(const std::vector<std::string>& argv, int netns_fd) {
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

std::string Describe(const Child& c) {
  return std::string("coplan-") + RoleName(c.role) + (c.role == Role::kMapper ? "" : " " + std::to_string(c.index));
}

std::string ReplicaDir(const std::string& out, int agent) { return out + "/agent_" + std::to_string(agent); }

// The pseudo-terminal an agent's robot serves its K30 at (--robots k30-pty).
std::string PtyPath(const std::string& out, int agent) { return out + "/k30_agent_" + std::to_string(agent) + ".pty"; }

std::string HostKey(Role role, int index) { return std::string(RoleName(role)) + " " + std::to_string(index); }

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

// The processes of a scenario, in start order: the mapper; per formation its fusion (central
// mode; in consensus the agents are the fusion) and its planner; the stand-in robots (--robots);
// the agents. Replicated: the agents alone (each is the mission's fusion, mapper and planner),
// and the mapper as its recorder when asked for.
std::vector<Child> Processes(const MissionLayout& lo, const RobotPlan& robots, bool recorder) {
  std::vector<Child> ps;
  if (!lo.replicated || recorder) ps.push_back({Role::kMapper, 0});
  for (size_t f = 0; f < lo.formations.size() && !lo.replicated; ++f) {
    if (!lo.consensus) ps.push_back({Role::kFusion, static_cast<int>(f)});
    ps.push_back({Role::kPlanner, static_cast<int>(f)});
  }
  if (robots.Starts())
    for (int id : robots.agents) ps.push_back({Role::kRobotSim, id});
  for (size_t id = 0; id < AgentLayout(lo).size(); ++id) ps.push_back({Role::kAgent, static_cast<int>(id)});
  return ps;
}

// --print-processes: ROLE INDEX FORMATION per process (the mapper serves every formation: "-").
void PrintProcesses(const std::vector<Child>& ps, const MissionLayout& lo) {
  const auto layout = AgentLayout(lo);
  for (const auto& c : ps) {
    const int f =
        c.role == Role::kAgent || c.role == Role::kRobotSim ? layout[static_cast<size_t>(c.index)].formation : c.index;
    std::cout << HostKey(c.role, c.index) << " " << (c.role == Role::kMapper ? "-" : std::to_string(f)) << "\n";
  }
}

std::pair<Role, int> WatcherHost(const std::vector<Child>& ps) {
  for (const Child& c : ps)
    if (c.role == Role::kMapper) return {c.role, c.index};
  for (const Child& c : ps)
    if (c.role == Role::kAgent) return {c.role, c.index};
  return {Role::kMapper, 0};
}

}  // namespace coplan
