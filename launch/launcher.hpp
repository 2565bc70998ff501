#pragma once
#include <map>
#include <string>
#include <vector>

#include "coplan/node.hpp"

namespace coplan {

struct LaunchArgs {
  std::string config, out;
  std::vector<std::string> overrides;
  std::string dds = "fast";  // fast | cyclone | mixed (agents on Cyclone, the rest on Fast DDS)
  std::string mode;          // lockstep | realtime (default: runtime.mode)
  int domain = 0;
  std::string security;  // --security DIR: DDS Security for every process (deploy/security/make-pki.sh)
  bool no_figures = false;
  bool recorder = false;                    // the replicated ensemble: coplan-mapper as the mission's recorder too
  std::vector<std::string> kill_agents;     // "ID@STEP": SIGKILL agent ID once it reports STEP
  std::vector<std::string> restart_agents;  // "ID@STEP": restart agent ID (--rejoin) once its formation reaches STEP
  std::vector<std::string> stop_agents;     // "ID@STEP:SECONDS": SIGSTOP agent ID at STEP, SIGCONT it SECONDS later
  int kill_mapper = -1;  // STEP: SIGKILL the mapper once formation 0 reaches STEP (central mode: the run fails)
  std::vector<std::string>
      kill_planners;          // "F@STEP": SIGKILL formation F's planner once F reaches STEP (consensus mode)
  std::string start_shuffle;  // "SEED:MAX_S": start the processes in a shuffled order, each after a random delay in [0,
                              // MAX_S] s
  bool latency = false;       // agents write DIR/latency_agent_<id>.json
  bool print_processes = false;  // print "ROLE INDEX" per process of the scenario and exit
  std::string netns_file;        // multi-host rehearsal: "ROLE INDEX NETNS ADDRESS" per process (see ReadHosts)
  std::string truth = "shared";  // shared: a simulated truth is simulated once and mapped by every process; each: every
                                 // one simulates it
  std::string truth_file;        // set by RunLaunch when the truth is shared (not an option)
  std::string robots;            // sim | k30-pty | external, optionally :IDS (robots.hpp)
  std::vector<std::string> k30_faults;  // "ID:FAULT" for agent ID's coplan-robot-sim (--robots k30-pty)
  int foxglove_port = -1;               // --foxglove PORT: coplan-foxglove serves the mission live (observers.hpp)
  std::string record;                   // --record FILE.mcap: coplan-topic record writes every topic
  int watchers = 0;                     // --watchers N: watchers of the user's (coplan-foxglove, coplan-topic record)
  std::string discovery = "simple";     // --discovery simple | server (discovery.hpp)
  std::string discovery_host;           // set by RunLaunch (PlanDiscovery), not options
  int discovery_index_limit = 119;
  // Cyclone DDS with --discovery server (PlanDiscovery): each process's participant index and the
  // ADDRESS:INDEX of the processes it exchanges data with, by HostKey; empty: every index probed.
  std::map<std::string, int> discovery_index;
  std::map<std::string, std::vector<std::string>> discovery_peers;
  std::string naming = "coplan";  // --naming coplan | ros2: every process's (transport.naming; qos.hpp, Naming)
  std::string ros2_namespace;     // --ros2-namespace NS (with --naming ros2)
};

// Starts every process of the scenario, forwards SIGINT/SIGTERM, reaps the children; exit 0 when
// the mapper finished and no core process failed (a killed agent is reported, not a failure).
int RunLaunch(const LaunchArgs& a);

}  // namespace coplan
