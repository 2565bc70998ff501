// coplan-foxglove: a live view of a running mission (foxglove_view.hpp's channels over the
// Foxglove WebSocket protocol, and the page at "/"), until SIGINT or SIGTERM.
#pragma once
#include <string>

#include "coplan/node_cli.hpp"
#include "foxglove_server.hpp"

namespace coplan {

struct FoxgloveArgs {
  TransportCli transport;
  FoxgloveServerOptions server;
  double duration_s = 0;  // stop after this long (0: until interrupted)
};

int RunFoxglove(const FoxgloveArgs& a);

}  // namespace coplan
