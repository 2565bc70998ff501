#include "coplan/peer_watch.hpp"

#include <stdexcept>
#include <string>

namespace coplan {

PeerWatch::PeerWatch(int peers) {
  if (peers < 0) throw std::invalid_argument("PeerWatch: negative peer count " + std::to_string(peers));
  heard_.assign(static_cast<size_t>(peers), 0);
  lost_.assign(static_cast<size_t>(peers), 0);
}

size_t PeerWatch::Index(int p) const {
  if (p < 0 || p >= size())
    throw std::out_of_range("PeerWatch: peer " + std::to_string(p) + " outside 0.." + std::to_string(size() - 1));
  return static_cast<size_t>(p);
}

PeerWatch::Duration PeerWatch::Wait(int p, Duration start_wait, Duration heard_wait) const {
  if (lost(p)) return Duration(0);
  return heard(p) ? heard_wait : start_wait;
}

PeerWatch::Duration PeerWatch::WaitAny(const std::vector<int>& missing, Duration start_wait,
                                       Duration heard_wait) const {
  bool all_lost = true, unheard = false;
  for (int p : missing) {
    all_lost &= lost(p);
    unheard |= !heard(p);
  }
  if (all_lost) return Duration(0);
  return unheard ? start_wait : heard_wait;
}

PeerWatch::Change PeerWatch::Heard(int p) {
  const size_t i = Index(p);
  const bool first = !heard_[i], was_lost = lost_[i];
  heard_[i] = 1;
  lost_[i] = 0;
  return was_lost ? Change::kBack : first ? Change::kFirstHeard : Change::kNone;
}

PeerWatch::Change PeerWatch::Silent(int p) {
  const size_t i = Index(p);
  if (lost_[i]) return Change::kNone;
  lost_[i] = 1;
  return Change::kLost;
}

bool PeerWatch::Rejoining(int p) {
  const size_t i = Index(p);
  const bool was = lost_[i];
  lost_[i] = 0;
  return was;
}

int PeerWatch::lost_count() const {
  int n = 0;
  for (char l : lost_) n += l;
  return n;
}

std::vector<int> PeerWatch::lost_peers() const {
  std::vector<int> out;
  for (int p = 0; p < size(); ++p)
    if (lost_[static_cast<size_t>(p)]) out.push_back(p);
  return out;
}

bool PeerWatch::StandsIn(int p) const {
  for (int s = 0; s < p; ++s)
    if (!lost(s)) return false;
  return !lost(p);
}

}  // namespace coplan
