#include "discovery.hpp"

#include <algorithm>
#include <csignal>
#include <iostream>

#include <sys/wait.h>

#include "coplan/transport.hpp"

#include "launcher.hpp"

namespace coplan {

namespace {
// Participants beyond the mission's on a host: the launcher's own watcher, coplan-foxglove,
// coplan-topic record and a user's tool or two.
constexpr int kSpareParticipants = 6;

// The formation a process serves (-1: the mapper, all of them).
int FormationOf(const Child& c, const std::vector<AgentRef>& agents) {
  switch (c.role) {
    case Role::kAgent:
    case Role::kRobotSim:
      return agents.at(static_cast<size_t>(c.index)).formation;
    case Role::kFusion:
    case Role::kPlanner:
      return c.index;
    case Role::kMapper:
      return -1;
  }
  return -1;
}

bool ExchangeOneWay(const Child& x, const Child& y, const MissionLayout& lo, const std::vector<AgentRef>& agents) {
  const bool same = FormationOf(x, agents) == FormationOf(y, agents);
  switch (x.role) {
    case Role::kMapper:
      return y.role != Role::kRobotSim;
    case Role::kRobotSim:
      return y.role == Role::kAgent && y.index == x.index;
    case Role::kAgent:
      if (y.role == Role::kFusion) return same;
      if (y.role == Role::kAgent || y.role == Role::kPlanner) return same || lo.consensus;
      return false;
    case Role::kFusion:
      return y.role == Role::kPlanner;
    case Role::kPlanner:
      return false;  // the rest is the other way round
  }
  return false;
}

// Cyclone's participant indices 0..kSpareParticipants-1 stay free for the participants that
// probe every index (the launcher's watcher, coplan-foxglove, a user's tool): they take the
// lowest free one, and may start before the mission's processes.
void PlanTopology(const std::vector<Child>& processes, const std::map<std::string, Host>& hosts,
                  const MissionLayout& lo, LaunchArgs* a) {
  auto address = [&](const Child& c) {
    return hosts.empty() ? std::string("127.0.0.1") : hosts.at(HostKey(c.role, c.index)).address;
  };
  std::map<std::string, int> next;
  for (const auto& c : processes) {
    const int index = kSpareParticipants + next[address(c)]++;
    if (index > a->discovery_index_limit)
      throw InputError("--discovery server on Cyclone DDS: host " + address(c) + " runs more than " +
                       std::to_string(a->discovery_index_limit - kSpareParticipants + 1) +
                       " of the mission's processes (participant indices go up to 119)");
    a->discovery_index[HostKey(c.role, c.index)] = index;
  }
  for (const auto& c : processes) {
    std::vector<std::string>& peers = a->discovery_peers[HostKey(c.role, c.index)];
    for (const auto& d : processes)
      if (ExchangeData(c, d, lo))
        peers.push_back(address(d) + ":" + std::to_string(a->discovery_index.at(HostKey(d.role, d.index))));
  }
}

}  // namespace

bool ExchangeData(const Child& x, const Child& y, const MissionLayout& lo) {
  if (x.role == y.role && x.index == y.index) return false;
  const std::vector<AgentRef> agents = AgentLayout(lo);
  return ExchangeOneWay(x, y, lo, agents) || ExchangeOneWay(y, x, lo, agents);
}

void PlanDiscovery(const std::vector<Child>& processes, const std::map<std::string, Host>& hosts,
                   const MissionLayout& lo, LaunchArgs* a) {
  if (a->discovery != "server") return;
  if (a->dds == "mixed")
    throw InputError(
        "--discovery server with --dds mixed: Fast DDS's clients learn only from their discovery servers, which a "
        "Cyclone DDS participant does not speak to; use --dds fast or --dds cyclone, or simple discovery");
  if (!a->security.empty())
    throw InputError(
        "--discovery server with --security: the discovery servers have no identity in make-pki.sh's material; "
        "secure missions use simple discovery");
  std::map<std::string, int> per_host;
  for (const auto& c : processes) ++per_host[hosts.empty() ? "" : hosts.at(HostKey(c.role, c.index)).address];
  int most = 0;
  for (const auto& [h, n] : per_host) most = std::max(most, n);
  a->discovery_index_limit = std::min(119, most + kSpareParticipants);
  const bool mapper =
      std::any_of(processes.begin(), processes.end(), [](const Child& c) { return c.role == Role::kMapper; });
  if (a->dds == "cyclone" && mapper) PlanTopology(processes, hosts, lo, a);
  // The mapper's host (the first process's in a mission without a mapper: the replicated ensemble).
  auto server_side =
      std::find_if(processes.begin(), processes.end(), [](const Child& c) { return c.role == Role::kMapper; });
  if (server_side == processes.end()) server_side = processes.begin();
  a->discovery_host = hosts.empty() ? "127.0.0.1" : hosts.at(HostKey(server_side->role, server_side->index)).address;
}

std::vector<std::string> DiscoveryArgs(const LaunchArgs& a, const std::string& host_key) {
  std::vector<std::string> v;
  if (a.naming != "coplan") v.insert(v.end(), {"--naming", a.naming});
  if (!a.ros2_namespace.empty()) v.insert(v.end(), {"--ros2-namespace", a.ros2_namespace});
  if (a.discovery != "server") return v;
  v.insert(v.end(), {"--discovery", "server", "--discovery-host", a.discovery_host, "--discovery-index-limit",
                     std::to_string(a.discovery_index_limit)});
  const auto index = a.discovery_index.find(host_key);
  if (index == a.discovery_index.end()) return v;
  v.insert(v.end(), {"--discovery-index", std::to_string(index->second)});
  for (const auto& p : a.discovery_peers.at(host_key)) v.insert(v.end(), {"--discovery-peer", p});
  return v;
}

void ApplyDiscovery(const LaunchArgs& a, TransportCli* t) {
  t->naming = a.naming;
  t->ros2_namespace = a.ros2_namespace;
  if (a.discovery != "server") return;
  t->discovery = a.discovery;
  t->discovery_host = a.discovery_host;
  t->discovery_index_limit = a.discovery_index_limit;
}

DiscoveryServers::DiscoveryServers(const LaunchArgs& a, const std::string& bin, int netns_fd) {
  if (a.discovery != "server" || a.dds != "fast") return;
  for (int id = 0; id < kDiscoveryServers; ++id) {
    std::vector<std::string> argv = {bin + "/coplan-discovery", "--id", std::to_string(id), "--domain",
                                     std::to_string(a.domain)};
    if (a.discovery_host != "127.0.0.1") argv.insert(argv.end(), {"--interface", a.discovery_host});
    pids_.push_back(Spawn(argv, netns_fd));
  }
  std::cerr << "coplan-launch: discovery servers 0 and 1 on " << a.discovery_host << " (ports "
            << DiscoveryServerPort(a.domain, 0) << ", " << DiscoveryServerPort(a.domain, 1) << ")\n";
}

DiscoveryServers::~DiscoveryServers() {
  for (pid_t p : pids_) kill(p, SIGTERM);
  for (pid_t p : pids_) waitpid(p, nullptr, 0);
}

}  // namespace coplan
