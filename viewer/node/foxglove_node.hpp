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
  double duration_s = 0;     // stop after this long (0: until interrupted)
  bool best_effort = false;  // --best-effort: the view's readers best effort (the writers never repair for it)
  bool off_path = false;     // --off-path: read only MissionView::OffPathKinds() (no reading, estimate, waypoint)
  bool idle = false;         // --idle: SCHED_IDLE, the CPU only when the mission's processes leave it
  int nice = 10;             // without idle, the process's niceness
  std::string ready_file;    // created once the readers exist (coplan-launch waits for it)
};

int RunFoxglove(const FoxgloveArgs& a);

}  // namespace coplan
