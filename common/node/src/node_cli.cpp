#include "coplan/node_cli.hpp"

namespace coplan {

void AddTransportOptions(CLI::App& app, TransportCli* t) {
  app.add_option("--dds", t->dds, "DDS vendor: fast or cyclone")->check(CLI::IsMember({"fast", "cyclone"}))->capture_default_str();
  app.add_option("--domain", t->domain, "DDS domain id (0-232)")->check(CLI::Range(0, 232))->capture_default_str();
  app.add_option("--interface", t->interfaces,
                 "IPv4 address of a network interface to use (repeatable); default: loopback only");
  app.add_option("--peer", t->peers, "IPv4 address of a unicast discovery peer (repeatable)");
}

TransportOptions ToTransportOptions(const TransportCli& t, const std::string& name) {
  TransportOptions o;
  if (!ParseVendor(t.dds, &o.vendor)) throw InputError("--dds: unknown vendor '" + t.dds + "' (fast, cyclone)");
  o.domain_id = t.domain;
  o.interfaces = t.interfaces;
  o.peers = t.peers;
  o.name = name;
  std::string why;
  if (!o.IsValid(&why)) throw InputError("transport options: " + why);
  return o;
}

}  // namespace coplan
