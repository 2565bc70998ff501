// DDS options shared by every coplan process: --dds, --domain, --interface, --peer.
#pragma once
#include <string>
#include <vector>

#include "coplan/cli.hpp"
#include "coplan/transport.hpp"

namespace coplan {

struct TransportCli {
  std::string dds = "fast";
  int domain = 0;
  std::vector<std::string> interfaces;
  std::vector<std::string> peers;
};

// Registers the options on app (validated by CLI11: bad value -> exit 2 naming the option).
void AddTransportOptions(CLI::App& app, TransportCli* t);
// Builds TransportOptions; throws InputError naming the option on a bad value.
TransportOptions ToTransportOptions(const TransportCli& t, const std::string& participant_name);

}  // namespace coplan
