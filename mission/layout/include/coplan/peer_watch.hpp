// Liveness of a role's peers, one policy for every process (agents for coplan-fusion, consensus
// neighbours for coplan-agent, the planner for an agent, the mapper for a planner):
//  - a peer never heard may still be starting: it gets the start wait (the step timeout);
//  - a peer heard before gets the heard wait (a multiple of the agent timeout, step_budget.hpp:
//    it may itself be waiting out a silent peer of its own);
//  - a peer that stays silent through its wait is lost: from then on it is only looked for (a
//    zero wait), so a dead peer costs one wait, not one per step;
//  - a lost peer that speaks again, or announces it is rejoining, is back: waited for again.
// Take-over: of peers ranked by slot, the lowest one not lost stands in for the rest (consensus:
// the formation's publisher). Pure: no clock of its own, so it is tested with a fake one.
#pragma once
#include <chrono>
#include <vector>

namespace coplan {

class PeerWatch {
 public:
  using Duration = std::chrono::milliseconds;
  enum class Change {
    kNone,        // nothing new
    kFirstHeard,  // heard for the first time
    kBack,        // heard again after being lost
    kLost,        // silent through its wait: lost
  };
  // Peers 0..peers-1 (slots or ids, as the caller numbers them), none heard, none lost.
  explicit PeerWatch(int peers);
  int size() const { return static_cast<int>(heard_.size()); }
  bool heard(int p) const { return heard_.at(Index(p)) != 0; }
  bool lost(int p) const { return lost_.at(Index(p)) != 0; }
  // How long to wait for peer p's next message.
  Duration Wait(int p, Duration start_wait, Duration heard_wait) const;
  // The same for a step's messages still missing from several peers: zero when every one is
  // lost, the start wait when one of them was never heard, else the heard wait.
  Duration WaitAny(const std::vector<int>& missing, Duration start_wait, Duration heard_wait) const;
  // A message from p arrived.
  Change Heard(int p);
  // p's wait ran out without its message: lost (kLost once; kNone when already lost).
  Change Silent(int p);
  // p announced it is rejoining: no longer lost (true if it was).
  bool Rejoining(int p);
  int lost_count() const;
  std::vector<int> lost_peers() const;  // ascending
  // Whether slot p is the lowest slot not lost (every lower slot is): the take-over rule.
  bool StandsIn(int p) const;

 private:
  size_t Index(int p) const;
  std::vector<char> heard_, lost_;
};

}  // namespace coplan
