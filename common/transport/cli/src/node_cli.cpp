#include "coplan/node_cli.hpp"

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

namespace coplan {

void AddTransportOptions(CLI::App& app, TransportCli* t) {
  app.add_option("--dds", t->dds, "DDS vendor: fast or cyclone")
      ->check(CLI::IsMember({"fast", "cyclone"}))
      ->capture_default_str();
  app.add_option("--domain", t->domain, "DDS domain id (0-232)")->check(CLI::Range(0, 232))->capture_default_str();
  app.add_option("--interface", t->interfaces,
                 "IPv4 address of a network interface to use (repeatable); default: loopback only");
  app.add_option("--peer", t->peers, "IPv4 address of a unicast discovery peer (repeatable)");
  app.add_option(
         "--security", t->security,
         "DDS Security: the mission's material (deploy/security/make-pki.sh); the identity is DIR/<participant name>")
      ->check(CLI::ExistingDirectory);
  app.add_option("--discovery", t->discovery,
                 "participant discovery: simple (the vendors' own) or server (Fast DDS: clients of the two discovery "
                 "servers coplan-launch starts; Cyclone DDS: the peers only, no multicast)")
      ->check(CLI::IsMember({"simple", "server"}))
      ->capture_default_str();
  app.add_option("--discovery-host", t->discovery_host,
                 "with --discovery server on Fast DDS: the IPv4 address the discovery servers listen on")
      ->capture_default_str();
  app.add_option("--discovery-index-limit", t->discovery_index_limit,
                 "with --discovery server on Cyclone DDS: the highest participant index probed on each peer "
                 "(the most participants a host runs, minus one)")
      ->check(CLI::Range(1, 119))
      ->capture_default_str();
  app.add_option("--discovery-index", t->discovery_index,
                 "with --discovery server on Cyclone DDS: this participant's participant index (coplan-launch gives "
                 "each process one; default: the lowest free)")
      ->check(CLI::Range(0, 119));
  app.add_option("--discovery-peer", t->discovery_peers,
                 "with --discovery server on Cyclone DDS: ADDRESS:INDEX of a participant to announce this one to "
                 "(repeatable; coplan-launch gives each process those it exchanges data with); default: every index "
                 "on every peer");
  app.add_option("--naming", t->naming,
                 "topic and type names on the wire (transport.naming): coplan (coplan/Measurement, keyed) or ros2 "
                 "(rt/coplan/measurement, coplan_msgs::msg::dds_::Measurement_, keyless: ROS 2 nodes see the mission)")
      ->check(CLI::IsMember({"coplan", "ros2"}))
      ->capture_default_str();
  app.add_option("--ros2-namespace", t->ros2_namespace,
                 "with --naming ros2: the mission's topics go under this ROS 2 namespace (rt/NS/coplan/...)");
}

TransportOptions ToTransportOptions(const TransportCli& t, const std::string& name) {
  TransportOptions o;
  if (!ParseVendor(t.dds, &o.vendor)) throw InputError("--dds: unknown vendor '" + t.dds + "' (fast, cyclone)");
  o.domain_id = t.domain;
  o.interfaces = t.interfaces;
  o.peers = t.peers;
  o.name = name;
  o.discovery.mode = t.discovery == "server" ? Discovery::kServer : Discovery::kSimple;
  o.discovery.server_host = t.discovery_host;
  o.discovery.index_limit = t.discovery_index_limit;
  o.discovery.participant_index = t.discovery_index;
  for (const auto& p : t.discovery_peers) {
    const size_t colon = p.rfind(':');
    char* end = nullptr;
    const long index = colon == std::string::npos ? -1 : std::strtol(p.c_str() + colon + 1, &end, 10);
    if (colon == std::string::npos || colon + 1 == p.size() || *end != '\0' || index < 0 || index > 119)
      throw InputError("--discovery-peer '" + p +
                       "': expected ADDRESS:INDEX, an IPv4 address and a participant index 0-119");
    o.discovery.index_peers.push_back({p.substr(0, colon), static_cast<int>(index)});
  }
  if (!ParseNaming(t.naming, &o.naming)) throw InputError("--naming: unknown naming '" + t.naming + "' (coplan, ros2)");
  o.ros2_namespace = t.ros2_namespace;
  std::string why;
  if (!o.IsValid(&why)) throw InputError("transport options: " + why);
  if (!t.security.empty()) {
    if (o.naming == Naming::kRos2)
      throw InputError(
          "--naming ros2 with --security: the mission's permissions (make-pki.sh) grant coplan's topics and "
          "partitions, not ROS 2's; secure missions use --naming coplan");
    if (t.domain > 230)
      throw InputError("--domain " + std::to_string(t.domain) +
                       ": with --security at most 230 (the mission's grants cover domains 0..230)");
    std::error_code ec;
    o.security.dir = std::filesystem::absolute(t.security, ec).lexically_normal().string();
    o.security.identity = t.identity.empty() ? name : t.identity;
    why = SecurityProblem(o.security);
    if (!why.empty()) throw InputError("--security " + t.security + ": " + why);
  } else if (!std::getenv("COPLAN_UNAUTHENTICATED_OK")) {
    std::cerr << name +
                     ": warning: DDS Security is off: any participant on the domain can read and write this mission's "
                     "topics (--security DIR)\n";
  }
  return o;
}

}  // namespace coplan
