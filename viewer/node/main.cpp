// coplan-foxglove: watch a running mission in Foxglove or in a browser.
#include <CLI/CLI.hpp>

#include "foxglove_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Live view of a coplan mission: Foxglove WebSocket protocol and a page at /", "coplan-foxglove"};
  coplan::FoxgloveArgs a;
  coplan::AddTransportOptions(app, &a.transport);
  app.add_option("--port", a.server.port, "TCP port to serve on (0: any free port, printed)");
  app.add_option("--bind", a.server.bind, "address to serve on (default loopback; 0.0.0.0: every interface)");
  app.add_option("--max-client-buffer", a.server.max_client_buffer,
                 "bytes queued for one client before it is dropped as not reading")
      ->check(CLI::Range(size_t{1} << 16, size_t{1} << 31));
  app.add_option("--duration", a.duration_s, "stop after S seconds (default: until SIGINT or SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--best-effort", a.best_effort,
               "read the mission best effort (the mission's writers never repair for the view; a lost sample is a "
               "lost frame): see docs/GUIDE.md for what it costs each vendor");
  app.add_flag("--off-path", a.off_path,
               "read only what is written off the measurement -> waypoint path (maps, statuses, probes, theta): "
               "no send is added to the path's writers; no readings, estimates or waypoints are shown or passed "
               "through (coplan-launch --foxglove in real time)");
  app.add_flag("--idle", a.idle,
               "run as SCHED_IDLE: a core only when the mission leaves one (starved while the machine is busy)");
  app.add_option("--nice", a.nice, "without --idle: the server's niceness (default 10)")->check(CLI::Range(0, 19));
  app.add_option("--ready-file", a.ready_file, "create this file once every topic's reader exists (coplan-launch)");
  return coplan::RunMain(app, argc, argv, [&] { return coplan::RunFoxglove(a); });
}
