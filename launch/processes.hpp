// The launcher's children: what each process is, how it is started (in a network namespace
// when given), in which order, and the signal that stops the launch.
#pragma once
#include <atomic>
#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include <sys/resource.h>
#include <sys/types.h>

#include "coplan/mission_layout.hpp"

#include "robots.hpp"
#include "roles.hpp"

namespace coplan {

struct Child {
  Role role = Role::kAgent;
  int index = 0;  // agent id or formation
  pid_t pid = -1;
  bool done = false;
  int status = 0;
  bool killed_by_us = false;
  struct rusage usage {};  // what it used, from wait4 (processes.json)
};

std::string Describe(const Child& c);
// The pseudo-terminal an agent's robot serves its K30 at (--robots k30-pty).
std::string PtyPath(const std::string& out, int agent);
// Where agent `agent` of a replicated mission writes its replica's outputs.
std::string ReplicaDir(const std::string& out, int agent);
// "ROLE INDEX": a process's line in a hosts file and --print-processes.
std::string HostKey(Role role, int index);
// When to start each of n processes: in order and at once, or (spec "SEED:MAX_S", fault
// injection for start-up in any order) shuffled, each at a random delay in [0, MAX_S] s. Throws
// InputError on a bad spec.
std::vector<std::pair<size_t, std::chrono::steady_clock::time_point>> StartOrder(const std::string& spec, size_t n);
// The processes of a scenario, in start order: the mapper; per formation its fusion (central
// mode; in consensus the agents are the fusion) and its planner; the stand-in robots (--robots);
// the agents.
std::vector<Child> Processes(const MissionLayout& lo, const RobotPlan& robots, bool recorder = false);
// Where the watchers (observers.hpp) run: on the mapper's host, or without a mapper (the
// replicated ensemble) on the first agent's.
std::pair<Role, int> WatcherHost(const std::vector<Child>& ps);
// --print-processes: ROLE INDEX FORMATION per process (the mapper serves every formation: "-").
void PrintProcesses(const std::vector<Child>& ps, const MissionLayout& lo);

// The folder of the coplan programs (the launcher's own).
std::string SelfDir();
// Starts argv; netns_fd >= 0: the child joins that network namespace before exec.
pid_t Spawn(const std::vector<std::string>& argv, int netns_fd = -1);

// s is one whole number (std::stod's syntax, nothing after it).
bool ParseNumber(const std::string& s, double* v);

// The signal (SIGINT, SIGTERM) the launcher received, 0 before one came; OnLaunchSignal is its handler.
std::atomic<int>& LaunchSignal();
void OnLaunchSignal(int s);

}  // namespace coplan
