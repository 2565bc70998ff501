// --discovery server (transport.hpp, DiscoveryOptions): the mission's discovery servers and the
// discovery options every process is given.
#pragma once
#include <map>
#include <string>
#include <vector>

#include <sys/types.h>

#include "coplan/node_cli.hpp"

#include "hosts.hpp"
#include "processes.hpp"

namespace coplan {

struct LaunchArgs;

// Where the servers listen (the mapper's host; loopback on one host) and the participant index
// limit Cyclone probes (the most processes one host runs, with room for the launcher's own and
// the watchers'). Sets a's discovery_host and discovery_index_limit; InputError on --discovery
// server with --dds mixed (a Fast DDS client sees only what its servers know, and a Cyclone
// participant does not speak to them).
void PlanDiscovery(const std::vector<Child>& processes, const std::map<std::string, Host>& hosts, LaunchArgs* a);
// The transport options of discovery (none for simple discovery) and naming (none for coplan's)
// for a process, as arguments and into the launcher's own participant's options.
std::vector<std::string> DiscoveryArgs(const LaunchArgs& a);
void ApplyDiscovery(const LaunchArgs& a, TransportCli* t);

// The two coplan-discovery processes of a Fast DDS mission with --discovery server, started at
// construction (in the mapper's namespace when there is one), stopped (SIGTERM) and reaped at
// destruction. Nothing for simple discovery or Cyclone.
class DiscoveryServers {
 public:
  DiscoveryServers(const LaunchArgs& a, const std::string& bin, int netns_fd);
  ~DiscoveryServers();
  DiscoveryServers(const DiscoveryServers&) = delete;
  DiscoveryServers& operator=(const DiscoveryServers&) = delete;

 private:
  std::vector<pid_t> pids_;
};

}  // namespace coplan
