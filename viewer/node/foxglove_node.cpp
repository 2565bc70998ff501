#include "foxglove_node.hpp"

#include <chrono>
#include <iostream>

#include "coplan/mission_tap.hpp"
#include "viewer_page.hpp"

namespace coplan {

int RunFoxglove(const FoxgloveArgs& a) {
  InstallStopHandler();
  FoxgloveServerOptions so = a.server;
  so.page = ViewerPage();
  FoxgloveServer server(so, MissionView::Channels());
  // The address, on one line a launcher or a test can read (the port may have been 0: any).
  std::cerr << "coplan-foxglove: serving ws://" << so.bind << ":" << server.port() << " (Foxglove) and http://" << so.bind
            << ":" << server.port() << "/ (the page)" << std::endl;
  Participant p(ToTransportOptions(a.transport, "coplan-foxglove"));
  MissionView view;
  MissionTap tap(p, [&](wire::TopicKind k, const void* s, int64_t t) {
    for (ViewMessage& m : view.On(k, s, t)) server.Publish(m);
  });
  TouchReadyFile(a.ready_file);
  Signal idle;
  const auto limit = a.duration_s > 0 ? std::chrono::duration<double>(a.duration_s) : std::chrono::hours(24 * 365);
  idle.WaitFor(std::chrono::duration_cast<std::chrono::steady_clock::duration>(limit), [] { return StopRequested().load(); });
  const FoxgloveServerStats st = server.stats();
  std::cerr << "coplan-foxglove: " << st.clients << " client(s), " << st.sent << " message(s) sent, " << st.dropped_clients
            << " client(s) dropped (not reading), " << st.malformed << " malformed client message(s) refused" << std::endl;
  return kExitOk;
}

}  // namespace coplan
