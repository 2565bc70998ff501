#include "launcher.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <arpa/inet.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <iostream>
#include <map>
#include <random>
#include <thread>

#include <nlohmann/json.hpp>

namespace coplan {
namespace {

std::atomic<int> g_signal{0};
void OnSignal(int s) { g_signal = s; }

struct Child {
  std::string role;  // agent, fusion, mapper, planner
  int index = 0;     // agent id or formation
  pid_t pid = -1;
  bool done = false;
  int status = 0;
  bool killed_by_us = false;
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
      std::fprintf(stderr, "coplan-launch: cannot join the network namespace for %s: %s\n", argv[0].c_str(), std::strerror(errno));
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

std::string Describe(const Child& c) { return "coplan-" + c.role + (c.role == "mapper" ? "" : " " + std::to_string(c.index)); }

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
  const bool ok = colon != std::string::npos && ParseNumber(spec.substr(0, colon), &seed) && seed >= 0 && seed <= 4294967295.0 &&
                  seed == std::floor(seed) && ParseNumber(spec.substr(colon + 1), &max_s) && max_s >= 0 && max_s <= 600;
  if (!ok) throw InputError("--start-shuffle '" + spec + "': expected SEED:MAX_S, a seed in 0..2^32-1 and a delay in [0, 600] s");
  std::mt19937 rng(static_cast<std::mt19937::result_type>(seed));
  std::shuffle(order.begin(), order.end(), rng);
  std::uniform_real_distribution<double> delay(0, max_s);
  for (auto& o : order) o.second = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(delay(rng)));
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
    if (role != "agent" && role != "fusion" && role != "planner" && role != "mapper")
      throw InputError(where + "unknown role '" + role + "' (agent, fusion, planner, mapper)");
    if (netns.find('/') != std::string::npos || netns == "." || netns == "..")
      throw InputError(where + "'" + netns + "' is not a network namespace name");
    in_addr a;
    if (inet_pton(AF_INET, address.c_str(), &a) != 1) throw InputError(where + "'" + address + "' is not an IPv4 address");
    if (!hosts.emplace(HostKey(role, index), Host{netns, address}).second)
      throw InputError(where + "a second line for " + HostKey(role, index));
  }
  for (const auto& k : needed)
    if (!hosts.count(k)) throw InputError("--netns " + path + ": no line for '" + k + "', a process of this scenario");
  return hosts;
}

int RunLaunch(const LaunchArgs& given) {
  LaunchArgs a = given;  // with the scenario's defaults filled in below
  // Validate the whole scenario once, before anything starts (exit 2 on a bad config).
  std::vector<std::string> sets = a.overrides;
  if (!a.mode.empty()) sets.push_back("runtime.mode=" + a.mode);
  const config::Scenario sc = LoadScenario(a.config, sets);
  const LoopOptions lo = ToLoopOptions(sc);
  const auto layout = AgentLayout(lo);
  std::map<int, int> kill_at, restart_at;
  for (const auto& s : a.kill_agents) {
    int id, step;
    if (!ParseAt(s, &id, &step) || id >= static_cast<int>(layout.size())) throw InputError("--kill-agent " + s + ": expected ID@STEP with a known agent id");
    kill_at[id] = step;
  }
  struct StopAt {
    int step = 0;
    double seconds = 0;
  };
  std::map<int, StopAt> stop_at;
  for (const auto& s : a.stop_agents) {
    int id = -1;
    StopAt st;
    const size_t colon = s.rfind(':');
    const bool ok = colon != std::string::npos && ParseAt(s.substr(0, colon), &id, &st.step) && id < static_cast<int>(layout.size()) &&
                    ParseNumber(s.substr(colon + 1), &st.seconds) && st.seconds > 0 && st.seconds <= 3600;
    if (!ok) throw InputError("--stop-agent " + s + ": expected ID@STEP:SECONDS with a known agent id and 0 < SECONDS <= 3600");
    stop_at[id] = st;
  }
  int kill_mapper_at = a.kill_mapper;
  std::map<int, int> kill_planner_at;
  for (const auto& s : a.kill_planners) {
    int f, step;
    if (!ParseAt(s, &f, &step) || f >= static_cast<int>(lo.formations.size())) throw InputError("--kill-planner " + s + ": expected F@STEP with a known formation");
    if (!lo.consensus) throw InputError("--kill-planner " + s + ": only in consensus mode (fusion.mode = consensus), where agents fall back to planning locally");
    kill_planner_at[f] = step;
  }
  for (const auto& s : a.restart_agents) {
    int id, step;
    if (!ParseAt(s, &id, &step) || id >= static_cast<int>(layout.size())) throw InputError("--restart-agent " + s + ": expected ID@STEP with a known agent id");
    restart_at[id] = step;
  }
  std::vector<std::string> needed = {HostKey("mapper", 0)};
  for (size_t f = 0; f < lo.formations.size(); ++f) {
    if (!lo.consensus) needed.push_back(HostKey("fusion", static_cast<int>(f)));
    needed.push_back(HostKey("planner", static_cast<int>(f)));
  }
  for (size_t id = 0; id < layout.size(); ++id) needed.push_back(HostKey("agent", static_cast<int>(id)));
  if (a.print_processes) {  // ROLE INDEX FORMATION (the mapper serves every formation: "-")
    for (const auto& k : needed) {
      const std::string role = k.substr(0, k.find(' '));
      const int index = std::stoi(k.substr(k.find(' ') + 1));
      const int f = role == "agent" ? layout[static_cast<size_t>(index)].formation : index;
      std::cout << k << " " << (role == "mapper" ? "-" : std::to_string(f)) << "\n";
    }
    return kExitOk;
  }
  if (a.out.empty()) throw InputError("--out: required (the output directory)");
  std::map<std::string, Host> hosts;
  std::map<std::string, int> netns_fds;  // namespace name -> open fd, checked before anything starts
  if (!a.netns_file.empty()) {
    if (!kill_at.empty() || !restart_at.empty() || !kill_planner_at.empty() || kill_mapper_at >= 0 || !stop_at.empty())
      throw InputError("--netns: fault injection (--kill-agent, --restart-agent) needs the launcher on the agents' network");
    hosts = ReadHosts(a.netns_file, needed);
    for (const auto& [key, h] : hosts) {
      if (netns_fds.count(h.netns)) continue;
      const std::string p = "/run/netns/" + h.netns;
      const int fd = open(p.c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0) throw InputError("--netns " + a.netns_file + ": network namespace '" + h.netns + "' (" + p + "): " + std::strerror(errno));
      netns_fds[h.netns] = fd;
    }
  }
  if (a.security.empty()) a.security = sc.runtime().security();  // --security wins over runtime.security
  if (!a.security.empty()) {
    // Fast DDS 2.9.1 (Debian 12) initiates the handshake with DH+MODP-2048 and sends its public
    // key as raw bytes; Cyclone DDS 0.10 expects a DER INTEGER there, so a secure pair fails
    // whenever the Fast DDS side initiates (README, "DDS Security").
    if (a.dds == "mixed")
      throw InputError("--security with --dds mixed: a Fast DDS 2.9 participant cannot authenticate with a Cyclone DDS 0.10 one "
                       "(their DH key agreement encodings differ); use --dds fast or --dds cyclone");
    // Every process's identity, checked before anything starts (exit 2 naming the file).
    for (const auto& k : needed) {
      std::istringstream ks(k);
      std::string role;
      int index = 0;
      ks >> role >> index;
      SecurityOptions so;
      so.dir = std::filesystem::absolute(a.security).lexically_normal().string();
      so.identity = ParticipantName(role, index);
      const std::string why = SecurityProblem(so);
      if (!why.empty()) throw InputError("--security " + a.security + ": " + why);
    }
  } else {
    std::cerr << "coplan-launch: warning: DDS Security is off: any participant on the domain can read and write this mission's topics (--security DIR)\n";
    setenv("COPLAN_UNAUTHENTICATED_OK", "1", 1);  // the processes do not repeat it
  }
  std::filesystem::create_directories(a.out);
  const std::string bin = SelfDir();
  const bool realtime = sc.runtime().mode() == "realtime";
  const long long start_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 (std::chrono::system_clock::now() + std::chrono::seconds(4)).time_since_epoch())  // discovery before step 0
                                 .count();
  auto common = [&](const std::string& vendor) {
    std::vector<std::string> v = {"--config", a.config, "--dds", vendor, "--domain", std::to_string(a.domain)};
    if (!a.security.empty()) v.insert(v.end(), {"--security", a.security});
    for (const auto& s : sets) {
      v.push_back("--set");
      v.push_back(s);
    }
    if (realtime) {
      v.push_back("--start-ns");
      v.push_back(std::to_string(start_ns));
    }
    return v;
  };
  const std::string agent_vendor = a.dds == "mixed" ? "cyclone" : a.dds;
  const std::string core_vendor = a.dds == "mixed" ? "fast" : a.dds;
  auto command = [&](const std::string& role, int index, bool rejoin) {
    std::vector<std::string> v = {bin + "/coplan-" + role};
    const auto c = common(role == "agent" ? agent_vendor : core_vendor);
    v.insert(v.end(), c.begin(), c.end());
    if (!hosts.empty()) {  // bind to this host's address; every other host is a unicast discovery peer
      const std::string self = hosts.at(HostKey(role, index)).address;
      v.insert(v.end(), {"--interface", self});
      std::set<std::string> peers;
      for (const auto& [key, h] : hosts)
        if (h.address != self) peers.insert(h.address);
      for (const auto& p : peers) v.insert(v.end(), {"--peer", p});
    }
    if (role == "agent") {
      v.push_back("--id");
      v.push_back(std::to_string(index));
      if (rejoin) v.push_back("--rejoin");
      if (a.latency) v.insert(v.end(), {"--latency-out", a.out + "/latency_agent_" + std::to_string(index) + ".json"});
      if (lo.consensus) v.insert(v.end(), {"--share-out", a.out + "/share_agent_" + std::to_string(index) + ".json"});
    } else if (role == "mapper") {
      v.push_back("--out");
      v.push_back(a.out);
      if (a.no_figures) v.push_back("--no-figures");
    } else {
      v.push_back("--formation");
      v.push_back(std::to_string(index));
    }
    return v;
  };

  signal(SIGINT, OnSignal);
  signal(SIGTERM, OnSignal);
  std::vector<Child> children;
  children.push_back({"mapper", 0});
  for (size_t f = 0; f < lo.formations.size(); ++f) {
    if (!lo.consensus) children.push_back({"fusion", static_cast<int>(f)});  // consensus: the agents are the fusion
    children.push_back({"planner", static_cast<int>(f)});
  }
  for (size_t id = 0; id < layout.size(); ++id) children.push_back({"agent", static_cast<int>(id)});
  auto netns_fd = [&](const Child& c) { return hosts.empty() ? -1 : netns_fds.at(hosts.at(HostKey(c.role, c.index)).netns); };
  const auto order = StartOrder(a.start_shuffle, children.size());
  if (!a.start_shuffle.empty()) {
    std::string s;
    for (const auto& [i, at] : order)
      s += " " + children[i].role + " " + std::to_string(children[i].index) + " +" +
           std::to_string(std::chrono::duration<double>(at - order.front().second).count()).substr(0, 4) + " s;";
    std::cerr << "coplan-launch: start-shuffle:" << s << "\n";
  }
  for (const auto& [i, at] : order) {
    while (!g_signal && std::chrono::steady_clock::now() < at)  // the start-up test's delay (none without --start-shuffle)
      std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(at - std::chrono::steady_clock::now(), std::chrono::milliseconds(50)));
    children[i].pid = Spawn(command(children[i].role, children[i].index, false), netns_fd(children[i]));
  }
  std::cerr << "coplan-launch: " << children.size() << " processes (" << layout.size() << " agents, " << lo.formations.size()
            << " formations" << (hosts.empty() ? "" : ", one network namespace each") << "), dds " << a.dds << ", " << sc.runtime().mode() << ", outputs in " << a.out << "\n";

  // Fault injection watches the agents' status (on their vendor).
  std::unique_ptr<Participant> watch;
  std::unique_ptr<Reader<wire::AgentStatus>> status;
  if (!kill_at.empty() || !restart_at.empty() || !kill_planner_at.empty() || kill_mapper_at >= 0 || !stop_at.empty()) {
    TransportCli t;
    t.dds = agent_vendor;
    t.domain = a.domain;
    t.security = a.security;
    watch = std::make_unique<Participant>(ToTransportOptions(t, "coplan-launch"));
    status = watch->CreateReader<wire::AgentStatus>();
  }
  std::map<int, int> formation_step;  // highest step any agent of a formation reported
  struct Stopped {
    pid_t pid;
    std::chrono::steady_clock::time_point resume;
  };
  std::vector<Stopped> stopped;  // agents under SIGSTOP (--stop-agent), continued at `resume`
  auto kill_child = [&](const std::string& role, int index, int step) {  // fault injection
    for (auto& c : children)
      if (c.role == role && c.index == index && !c.done) {
        std::cerr << "coplan-launch: fault injection: killing " << Describe(c) << " at step " << step << "\n";
        c.killed_by_us = true;
        kill(c.pid, SIGKILL);
      }
  };
  bool failed = false, stop_sent = false;
  std::string failed_process, cause;  // the first failure (or the signal) that stopped the run
  auto signal_all = [&](int sig) {
    for (auto& c : children)
      if (!c.done && c.pid > 0) kill(c.pid, sig);
  };
  std::chrono::steady_clock::time_point grace_end{};
  for (;;) {
    if (g_signal && !stop_sent) {
      std::cerr << "coplan-launch: signal " << g_signal << ", stopping every process\n";
      if (cause.empty()) cause = std::string("coplan-launch received ") + strsignal(g_signal) + " (signal " + std::to_string(g_signal.load()) + ")";
      signal_all(g_signal);
      stop_sent = true;
      failed = true;
      grace_end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    }
    if (status) {
      wire::AgentStatus s;
      while (status->Take(&s, std::chrono::milliseconds(0))) {
        formation_step[s.formation_id] = std::max(formation_step[s.formation_id], s.step);
        auto it = kill_at.find(s.agent_id);
        if (it != kill_at.end() && s.step >= it->second) {
          kill_child("agent", s.agent_id, s.step);
          kill_at.erase(it);
        }
        auto st = stop_at.find(s.agent_id);
        if (st != stop_at.end() && s.step >= st->second.step) {
          for (auto& c : children)
            if (c.role == "agent" && c.index == s.agent_id && !c.done) {
              std::cerr << "coplan-launch: fault injection: stopping " << Describe(c) << " at step " << s.step << " for "
                        << st->second.seconds << " s\n";
              kill(c.pid, SIGSTOP);
              stopped.push_back({c.pid, std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                                          std::chrono::duration<double>(st->second.seconds))});
            }
          stop_at.erase(st);
        }
      }
      if (kill_mapper_at >= 0 && formation_step[0] >= kill_mapper_at) {
        kill_child("mapper", 0, formation_step[0]);
        kill_mapper_at = -1;
      }
      for (auto it = kill_planner_at.begin(); it != kill_planner_at.end();) {
        if (formation_step[it->first] >= it->second) {
          kill_child("planner", it->first, formation_step[it->first]);
          it = kill_planner_at.erase(it);
        } else {
          ++it;
        }
      }
      for (auto it = restart_at.begin(); it != restart_at.end();) {
        const AgentRef ref = layout[it->first];
        bool dead = false;
        for (auto& c : children) dead |= c.role == "agent" && c.index == it->first && c.done;
        if (dead && formation_step[ref.formation] >= it->second) {
          std::cerr << "coplan-launch: fault injection: restarting agent " << it->first << "\n";
          children.push_back({"agent", it->first});
          children.back().pid = Spawn(command("agent", it->first, true));
          it = restart_at.erase(it);
        } else {
          ++it;
        }
      }
    }
    for (auto it = stopped.begin(); it != stopped.end();) {
      if (std::chrono::steady_clock::now() >= it->resume || stop_sent) {
        std::cerr << "coplan-launch: fault injection: continuing pid " << it->pid << "\n";
        kill(it->pid, SIGCONT);
        it = stopped.erase(it);
      } else {
        ++it;
      }
    }
    // Reap.
    bool all_done = true, mapper_done = false;
    for (auto& c : children) {
      if (!c.done) {
        int st = 0;
        const pid_t r = waitpid(c.pid, &st, WNOHANG);
        if (r == c.pid) {
          c.done = true;
          c.status = st;
          const bool ok = WIFEXITED(st) && WEXITSTATUS(st) == 0;
          const bool agent_killed = c.role == "agent" && WIFSIGNALED(st);
          if (!ok && c.killed_by_us && c.role == "planner") {
            std::cerr << "coplan-launch: " << Describe(c) << " was killed; the agents plan locally\n";
          } else if (!ok && c.killed_by_us && c.role == "mapper" && lo.consensus) {
            std::cerr << "coplan-launch: the mapper was killed; the loop goes on (the shares' theta-hat in share_agent_*.json)\n";
          } else if (!ok && agent_killed) {
            std::cerr << "coplan-launch: " << Describe(c) << " was killed (signal " << WTERMSIG(st) << "); the others go on\n";
          } else if (!ok && !stop_sent) {
            const std::string how = WIFEXITED(st) ? "exit " + std::to_string(WEXITSTATUS(st)) : "signal " + std::to_string(WTERMSIG(st));
            std::cerr << "coplan-launch: " << Describe(c) << " failed (" << how << "); stopping the run\n";
            if (cause.empty()) {
              failed_process = Describe(c);
              cause = failed_process + (c.killed_by_us ? " killed by fault injection (" : " failed (") + how + ")";
            }
            failed = true;
            signal_all(SIGTERM);
            stop_sent = true;
            grace_end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
          }
        }
      }
      all_done &= c.done;
      mapper_done |= c.role == "mapper" && c.done && WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0;
    }
    if (all_done) break;
    if (mapper_done && grace_end == std::chrono::steady_clock::time_point{}) grace_end = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    if (grace_end != std::chrono::steady_clock::time_point{} && std::chrono::steady_clock::now() > grace_end) {
      signal_all(SIGKILL);  // stragglers after the grace period
      grace_end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // reap/poll period
  }
  for (const auto& [name, fd] : netns_fds) close(fd);
  if (failed) {
    if (!cause.empty()) RecordCause(a.out, failed_process, cause);
    return kExitRuntime;
  }
  bool mapper_killed = false;
  for (const auto& c : children) mapper_killed |= c.role == "mapper" && c.killed_by_us;
  if (mapper_killed)
    std::cerr << "coplan-launch: done; the mapper was killed, so no summary: the shares' theta-hat is in " << a.out
              << "/share_agent_*.json\n";
  else
    std::cerr << "coplan-launch: done; outputs in " << a.out << "/ (trace.csv, summary.json, map.nc" << (a.no_figures ? "" : ", fig_*.png") << ")\n";
  return kExitOk;
}

}  // namespace coplan
