// --discovery server (transport.hpp, DiscoveryOptions): the mission's discovery servers and the
// discovery options every process is given.
#pragma once
#include <map>
#include <string>
#include <vector>

#include <sys/types.h>

#include "coplan/mission_layout.hpp"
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
// On Cyclone DDS with a mapper (not the replicated ensemble) also the mission's topology: each
// process a participant index of its own and the processes it exchanges data with (ExchangeData)
// as its only discovery peers, so that discovery grows with the team, not with its square.
void PlanDiscovery(const std::vector<Child>& processes, const std::map<std::string, Host>& hosts,
                   const MissionLayout& lo, LaunchArgs* a);
// Whether two of a mission's processes exchange data (one writes a topic the other reads, in a
// partition the other's reader takes): the mapper with everyone but the robots, an agent with its
// formation's agents, fusion and planner and its own robot, every fusion with every planner
// (planners read every CenterEstimate); with consensus shares (lo.consensus) every agent with every
// agent and planner (the shares write the estimates and their parameters to everyone).
bool ExchangeData(const Child& x, const Child& y, const MissionLayout& lo);
// The transport options of discovery (none for simple discovery) and naming (none for coplan's)
// for a process (role and index; the launcher's own participants: none), as arguments and into
// the launcher's own participant's options.
std::vector<std::string> DiscoveryArgs(const LaunchArgs& a, const std::string& host_key = "");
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
