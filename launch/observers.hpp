// Processes that watch a mission without taking part in it: the live view (coplan-launch
// --foxglove PORT: coplan-foxglove) and the recording (--record FILE: coplan-topic record).
// They start before the mission, each saying when its readers exist (a ready file), so they
// see it from its first sample; they stop with SIGINT once every mission process is done. A
// watcher that fails never stops the mission; a recording that fails fails the launch.
#pragma once
#include <string>
#include <vector>

#include <sys/types.h>

namespace coplan {

struct LaunchArgs;

class Observers {
 public:
  // dds: the DDS options of the mapper's side (vendor, domain, security, interface and peers);
  // netns_fd: the mapper's host namespace (-1: none). realtime: the live view reads best effort
  // and off the path (the mission's writers neither wait nor repair for it, and the path's
  // writers do not send to it; in lockstep it reads everything reliably, as the recording always
  // does: the mission waits for its watchers, nothing is missed).
  Observers(const LaunchArgs& a, bool realtime, std::vector<std::string> dds, int netns_fd);
  // Spawns each and waits until it is ready; throws std::runtime_error when one exits or does
  // not get ready in time.
  void Start();
  // Notes (once) a watcher that exited while the mission runs.
  void Reap();
  // SIGINT to each, then waits (SIGKILL past the grace); false when the recording failed.
  bool Stop();
  int count() const { return static_cast<int>(w_.size()); }

 private:
  struct Watcher {
    std::string name;
    std::vector<std::string> argv;
    std::string ready;
    bool must_succeed = false;
    pid_t pid = -1;
    bool done = false;
    int status = 0;
  };
  std::vector<Watcher> w_;
  int netns_fd_;
};

}  // namespace coplan
