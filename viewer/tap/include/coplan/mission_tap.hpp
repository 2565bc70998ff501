// Reads every topic of a running mission (any vendor, any mode) and hands each sample to one
// callback, as the middleware delivers it: what coplan-foxglove and `coplan-topic record` watch.
// It never writes, and holds a sample no longer than one burst (TapGather).
#pragma once
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "coplan/transport.hpp"

namespace coplan {

// The partitions a reader of topic kind k reads (qos.hpp): every formation's for Waypoint, the
// first kMaxListedAgents agents' for the robot topics, the default partition for the others.
std::vector<std::string> ReadPartitionsOf(wire::TopicKind k);

// How the samples are handed over. window 0: from the middleware's threads as each comes. Else
// from the tap's own thread, in bursts: the first sample of a burst wakes it, it waits `window`
// for the rest (a step's samples come within a few ms), hands each over in arrival order and
// calls `after` once. A live view woken once per burst instead of once per sample costs the
// mission's processes far fewer context switches on the cores they share.
struct TapGather {
  std::chrono::milliseconds window{0};
  std::function<void()> after;
};

class MissionTap {
 public:
  // f(kind, plain struct of that kind, receive time in ns since the Unix epoch), one sample at a
  // time (the tap serialises the calls), from the thread TapGather says.
  using Callback = std::function<void(wire::TopicKind, const void*, int64_t)>;
  // Reads the kinds given (empty: every kind). Reliable readers (a recording: every sample, at
  // the cost of the writers repairing for it) or best-effort ones (a live view: the mission's
  // writers never wait, repair or keep history for it; on a loopback or a quiet link nothing is
  // lost; a loss costs one frame of the view).
  MissionTap(Participant& p, Callback f, bool reliable, const std::vector<wire::TopicKind>& kinds = {},
             TapGather gather = {});
  ~MissionTap();  // hands over what it gathered first
  // Matched writers over every topic (for a start-up wait).
  int Matched();
  // After a stop: returns once no sample has come for `quiet` (what the middleware still held is
  // handed over, gathered ones too: a watcher stopped as the mission ends misses nothing of its
  // end), or at `most`.
  void Drain(std::chrono::milliseconds quiet, std::chrono::milliseconds most);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Creates the (empty) file at path, when given: a watcher's sign to coplan-launch that its
// readers exist (--ready-file). Throws std::runtime_error naming the path when it cannot.
void TouchReadyFile(const std::string& path);

}  // namespace coplan
