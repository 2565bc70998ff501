// PeerWatch (peer_watch.hpp) driven by a fake clock: peers that send at given times, a receiver
// that waits what the watch says and advances the clock by what it waited.
#include "coplan/peer_watch.hpp"

#include <map>
#include <set>

#include <gtest/gtest.h>

namespace coplan {
namespace {

using ms = std::chrono::milliseconds;
constexpr ms kStartWait{5000};  // runtime.step_timeout_s
constexpr ms kHeardWait{1000};  // runtime.agent_timeout_s (times the role's factor)
constexpr ms kPeriod{100};      // a live peer's message arrives this long into a step

// One receiver and its peers on a fake clock. Peer p is silent over the steps in silent[p].
struct FakeMission {
  ms now{0};
  std::map<int, std::set<int>> silent;
  PeerWatch watch;
  std::vector<PeerWatch::Change> changes;  // of the last step, per peer
  explicit FakeMission(int peers) : watch(peers) {}

  // Step k: waits for every peer in turn as the watch says; a peer that sends within its wait
  // is heard (the clock advances to its message), else the whole wait passes and it is silent.
  void Step(int k) {
    changes.assign(static_cast<size_t>(watch.size()), PeerWatch::Change::kNone);
    const ms start = now;
    for (int p = 0; p < watch.size(); ++p) {
      const ms wait = watch.Wait(p, kStartWait, kHeardWait);
      const bool sends = !silent[p].count(k);
      const ms arrival = start + kPeriod;
      if (sends && arrival <= now + wait) {
        now = std::max(now, arrival);
        changes[static_cast<size_t>(p)] = watch.Heard(p);
      } else {
        now += wait;
        changes[static_cast<size_t>(p)] = watch.Silent(p);
      }
    }
  }
};

TEST(PeerWatch, ADeadPeerCostsOneHeardWaitThenNothingAndIsBackWhenItSpeaks) {
  FakeMission m(3);
  for (int k = 5; k < 9; ++k) m.silent[1].insert(k);  // peer 1 dead over steps 5..8
  m.Step(0);
  EXPECT_EQ(m.changes, std::vector<PeerWatch::Change>(3, PeerWatch::Change::kFirstHeard));
  for (int k = 1; k < 5; ++k) m.Step(k);
  const ms before = m.now;
  m.Step(5);
  EXPECT_EQ(m.changes[1], PeerWatch::Change::kLost);
  EXPECT_EQ(m.now - before, kPeriod + kHeardWait) << "the dead peer is waited for its heard wait, once";
  EXPECT_EQ(m.watch.lost_peers(), std::vector<int>{1});
  for (int k = 6; k < 9; ++k) {
    const ms t = m.now;
    m.Step(k);
    EXPECT_EQ(m.now - t, kPeriod) << "step " << k << ": a lost peer is only looked for";
    EXPECT_EQ(m.changes[1], PeerWatch::Change::kNone);
  }
  // Step 9 it speaks again: looked for with a zero wait, its message is there by then (it came
  // at the instant peer 0's did, which was waited for first): back.
  m.Step(9);
  EXPECT_EQ(m.changes[1], PeerWatch::Change::kBack);
  EXPECT_EQ(m.watch.lost_count(), 0);
  m.Step(10);
  EXPECT_EQ(m.changes[1], PeerWatch::Change::kNone);
}

TEST(PeerWatch, APeerNeverHeardGetsTheStartWaitAndIsLostAfterIt) {
  FakeMission m(2);
  m.silent[0] = {0, 1, 2};
  m.Step(0);
  EXPECT_EQ(m.changes[0], PeerWatch::Change::kLost);
  EXPECT_EQ(m.now, kStartWait) << "peer 0 may still be starting: the start wait; peer 1's message was already there";
  EXPECT_FALSE(m.watch.heard(0));
  EXPECT_TRUE(m.watch.heard(1));
  const ms t = m.now;
  m.Step(1);
  EXPECT_EQ(m.now - t, kPeriod);
}

TEST(PeerWatch, RejoiningClearsLostButNotHeard) {
  PeerWatch w(2);
  EXPECT_EQ(w.Silent(0), PeerWatch::Change::kLost);
  EXPECT_EQ(w.Silent(0), PeerWatch::Change::kNone);  // said once
  EXPECT_EQ(w.Wait(0, kStartWait, kHeardWait), ms(0));
  EXPECT_TRUE(w.Rejoining(0));
  EXPECT_FALSE(w.Rejoining(0));
  EXPECT_EQ(w.Wait(0, kStartWait, kHeardWait), kStartWait);  // never heard: may still be starting
  EXPECT_EQ(w.Heard(0), PeerWatch::Change::kFirstHeard);
  EXPECT_EQ(w.Wait(0, kStartWait, kHeardWait), kHeardWait);
}

TEST(PeerWatch, WaitAnyIsZeroOnlyWhenEveryMissingPeerIsLost) {
  PeerWatch w(3);
  w.Heard(0);
  w.Heard(1);
  EXPECT_EQ(w.WaitAny({0, 1}, kStartWait, kHeardWait), kHeardWait);
  EXPECT_EQ(w.WaitAny({0, 2}, kStartWait, kHeardWait), kStartWait);  // 2 may still be starting
  w.Silent(0);
  EXPECT_EQ(w.WaitAny({0}, kStartWait, kHeardWait), ms(0));
  EXPECT_EQ(w.WaitAny({0, 1}, kStartWait, kHeardWait), kHeardWait);
  EXPECT_EQ(w.WaitAny({}, kStartWait, kHeardWait), ms(0));
}

TEST(PeerWatch, TheLowestSlotNotLostStandsIn) {
  PeerWatch w(4);
  EXPECT_TRUE(w.StandsIn(0));
  EXPECT_FALSE(w.StandsIn(1));
  w.Silent(0);
  EXPECT_TRUE(w.StandsIn(1));  // a ring: agent 1 when agent 0 dies
  EXPECT_FALSE(w.StandsIn(2));
  w.Silent(1);
  EXPECT_TRUE(w.StandsIn(2));
  w.Heard(0);  // back: it publishes again
  EXPECT_TRUE(w.StandsIn(0));
  EXPECT_FALSE(w.StandsIn(2));
}

TEST(PeerWatch, RefusesAPeerOutsideItsRange) {
  EXPECT_THROW(PeerWatch(-1), std::invalid_argument);
  PeerWatch w(2);
  EXPECT_THROW(w.Heard(2), std::out_of_range);
  EXPECT_THROW(w.Silent(-1), std::out_of_range);
}

}  // namespace
}  // namespace coplan
