// coplan-discovery: one of a mission's two Fast DDS discovery servers (--discovery server):
// a participant that every other one of the domain sends its discovery to, and which hands each
// the others'. coplan-launch starts two (--id 0 and 1, the backup) on the mapper's host; it runs
// until SIGTERM or SIGINT.
#include <chrono>
#include <iostream>
#include <thread>

#include <CLI/CLI.hpp>

#include "coplan/node_cli.hpp"
#include "coplan/process.hpp"
#include "coplan/transport.hpp"

int main(int argc, char** argv) {
  CLI::App app{"A Fast DDS discovery server of a coplan mission (coplan-launch --discovery server)",
               "coplan-discovery"};
  coplan::TransportCli t;
  int id = 0;
  app.add_option("--id", id, "the server: 0 (primary) or 1 (backup)")
      ->check(CLI::Range(0, coplan::kDiscoveryServers - 1))
      ->required();
  app.add_option("--domain", t.domain, "DDS domain id (0-232)")->check(CLI::Range(0, 232))->capture_default_str();
  app.add_option("--interface", t.interfaces,
                 "the IPv4 address to listen on (the mission's --discovery-host); default: loopback");
  return coplan::RunMain(app, argc, argv, [&] {
    t.dds = "fast";
    t.discovery = "server";
    if (t.interfaces.size() > 1) throw coplan::InputError("--interface: one address (where the server listens)");
    if (!t.interfaces.empty()) t.discovery_host = t.interfaces.front();
    coplan::TransportOptions o = coplan::ToTransportOptions(t, "coplan-discovery-" + std::to_string(id));
    o.discovery.server_id = id;
    coplan::Participant p(o);
    coplan::InstallStopHandler();
    std::cerr << "coplan-discovery " << id << ": serving domain " << t.domain << " on " << t.discovery_host << ":"
              << coplan::DiscoveryServerPort(t.domain, id) << "\n";
    while (!coplan::StopRequested().load()) std::this_thread::sleep_for(coplan::kStopPollMs);
    return 0;
  });
}
