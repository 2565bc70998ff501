#include "foxglove_node.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <iostream>
#include <sched.h>

#include <sys/resource.h>

#include "coplan/mission_tap.hpp"

#include "viewer_page.hpp"

namespace coplan {

// A step's samples come within a few ms of its first: the view is made and sent once per burst,
// at most 10 ms after its first sample (the server's I/O thread woken once, not per message).
constexpr std::chrono::milliseconds kGatherWindow{10};

int RunFoxglove(const FoxgloveArgs& a) {
  InstallStopHandler();
  // A watcher yields the CPU to the mission: a niceness (by default 10: it still progresses on a
  // loaded machine), or SCHED_IDLE (a core only when the mission leaves one: starved while the
  // machine is busy); the middleware's threads, made after this, inherit it.
  if (a.idle) {
    sched_param none{};
    if (sched_setscheduler(0, SCHED_IDLE, &none) != 0)
      std::cerr << "coplan-foxglove: SCHED_IDLE refused (" << std::strerror(errno) << "); running at the default\n";
  } else if (a.nice != 0 && setpriority(PRIO_PROCESS, 0, a.nice) != 0) {
    std::cerr << "coplan-foxglove: --nice " << a.nice << " refused (" << std::strerror(errno)
              << "); running at the default\n";
  }
  FoxgloveServerOptions so = a.server;
  so.page = ViewerPage();
  FoxgloveServer server(so, MissionView::Channels());
  // The address, on one line a launcher or a test can read (the port may have been 0: any).
  std::cerr << "coplan-foxglove: serving ws://" << so.bind << ":" << server.port() << " (Foxglove) and http://"
            << so.bind << ":" << server.port() << "/ (the page)" << std::endl;
  Participant p(ToTransportOptions(a.transport, "coplan-foxglove"));
  MissionView view;
  std::vector<ViewMessage> batch;  // the tap's thread only
  TapGather gather{kGatherWindow, [&] { server.Publish(std::move(batch)), batch.clear(); }};
  MissionTap tap(
      p,
      [&](wire::TopicKind k, const void* s, int64_t t) {
        for (ViewMessage& m : view.On(k, s, t)) batch.push_back(std::move(m));
      },
      !a.best_effort, a.off_path ? MissionView::OffPathKinds() : std::vector<wire::TopicKind>{}, gather);
  TouchReadyFile(a.ready_file);
  Signal idle;
  const auto limit = a.duration_s > 0 ? std::chrono::duration<double>(a.duration_s) : std::chrono::hours(24 * 365);
  idle.WaitFor(std::chrono::duration_cast<std::chrono::steady_clock::duration>(limit),
               [] { return StopRequested().load(); });
  tap.Drain(std::chrono::milliseconds(300), std::chrono::seconds(5));
  const FoxgloveServerStats st = server.stats();
  std::cerr << "coplan-foxglove: " << st.clients << " client(s), " << st.sent << " message(s) sent, "
            << st.dropped_clients << " client(s) dropped (not reading), " << st.malformed
            << " malformed client message(s) refused" << std::endl;
  return kExitOk;
}

}  // namespace coplan
