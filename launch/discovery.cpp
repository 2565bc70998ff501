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
}  // namespace

void PlanDiscovery(const std::vector<Child>& processes, const std::map<std::string, Host>& hosts, LaunchArgs* a) {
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
  // The mapper's host (the first process's in a mission without a mapper: the replicated ensemble).
  auto server_side =
      std::find_if(processes.begin(), processes.end(), [](const Child& c) { return c.role == Role::kMapper; });
  if (server_side == processes.end()) server_side = processes.begin();
  a->discovery_host = hosts.empty() ? "127.0.0.1" : hosts.at(HostKey(server_side->role, server_side->index)).address;
}

std::vector<std::string> DiscoveryArgs(const LaunchArgs& a) {
  std::vector<std::string> v;
  if (a.naming != "coplan") v.insert(v.end(), {"--naming", a.naming});
  if (!a.ros2_namespace.empty()) v.insert(v.end(), {"--ros2-namespace", a.ros2_namespace});
  if (a.discovery != "server") return v;
  v.insert(v.end(), {"--discovery", "server", "--discovery-host", a.discovery_host, "--discovery-index-limit",
                     std::to_string(a.discovery_index_limit)});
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
