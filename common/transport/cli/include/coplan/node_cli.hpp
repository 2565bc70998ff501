// DDS options shared by every coplan process: --dds, --domain, --interface, --peer, --naming, ...
#pragma once
#include <string>
#include <vector>

#include "coplan/process.hpp"
#include "coplan/transport.hpp"

namespace coplan {

struct TransportCli {
  std::string dds = "fast";
  int domain = 0;
  std::vector<std::string> interfaces;
  std::vector<std::string> peers;
  std::string security;                      // --security DIR (deploy/security/make-pki.sh); empty: unauthenticated
  std::string identity;                      // --identity NAME (coplan-topic); default: the participant name
  std::string discovery = "simple";          // --discovery simple | server (DiscoveryOptions)
  std::string discovery_host = "127.0.0.1";  // --discovery-host: where Fast DDS's discovery servers listen
  int discovery_index_limit = 119;           // --discovery-index-limit: Cyclone's participant indices probed
  int discovery_index = -1;                  // --discovery-index: Cyclone's fixed participant index (-1: auto)
  std::vector<std::string> discovery_peers;  // --discovery-peer ADDRESS:INDEX (repeatable): Cyclone's topology
  std::string naming = "coplan";             // --naming coplan | ros2 (transport.naming; qos.hpp, Naming)
  std::string ros2_namespace;                // --ros2-namespace NS: topics rt/NS/coplan/... (with --naming ros2)
};

// Registers the options on app (validated by CLI11: bad value -> exit 2 naming the option).
void AddTransportOptions(CLI::App& app, TransportCli* t);
// Builds TransportOptions; throws InputError naming the option on a bad value, and naming the
// file when the security material is unusable (SecurityProblem). Without security, prints one
// warning line that the participant is unauthenticated (unless COPLAN_UNAUTHENTICATED_OK is set:
// the launcher warns once for its processes).
TransportOptions ToTransportOptions(const TransportCli& t, const std::string& participant_name);

}  // namespace coplan
