// coplan-agent's share of the distributed filter (fusion.mode = consensus): the exchanges of
// ConsensusShare's three phases with the graph neighbours over DDS, in lockstep. The agent of
// slot 0 publishes the formation's CenterEstimate and Parameters from its share (what the mapper
// and the planner read), as coplan-sim's consensus mode represents the formation by share 0;
// when it is lost, the next slot that knows it takes over.
#pragma once
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "coplan/consensus_fusion.hpp"
#include "coplan/formation_planner.hpp"
#include "coplan/node.hpp"
#include "coplan/peer_watch.hpp"

namespace coplan {

class ConsensusLink {
 public:
  ConsensusLink(Node& node, int agent_id, const AgentRef& me);
  ~ConsensusLink();
  // Step k with this agent's position and reading.
  void Step(int k, const Eigen::Vector2d& position, double reading);
  // This agent came back at step k0 (real time, --rejoin): its share starts afresh and adopts
  // the formation's identifier (theta-hat and covariance, from Parameters) as soon as it reads
  // one, so its identifier does not restart from the prior.
  void Rejoined(int k0);
  // Local fallback for the planner: a shadow of the formation's planner, fed every step with this
  // share's estimate and the mapper's latest probe; returns this agent's waypoint for k+1 (the
  // planner's own, when the planner process is alive, for the agent of slot 0).
  Eigen::Vector2d ShadowWaypoint(int k);
  // This share's final figures as JSON (theta-hat per term, filter steps): what survives when the
  // mapper, the recorder, does not.
  void WriteSummary(const std::string& path) const;
  // The peers the link needs before the first step (Node::AwaitPeers): the other agents'
  // consensus messages and the mapper's probes.
  std::vector<PeerNeed> Needs();

 private:
  ConsensusPayload Exchange(int k, int phase, ConsensusPayload own);
  // Neighbour j's (by index in the neighbour list) message for (k, phase, it) into *r, within
  // the wait of this mode; updates the watch, the counts and live_.
  bool Receive(int k, int phase, int it, size_t j, wire::ConsensusMsg* r);
  // Real time: sets the deadline of exchange (phase, it) of step k, from now (step_budget).
  void StartExchange(int k, int phase, int it);
  // How long to wait for neighbour slot nb's message of the exchange under way of step k.
  std::chrono::steady_clock::duration NeighbourWait(int k, int nb) const;
  // Sends m and keeps it with the one before it for the resender.
  void Send(const wire::ConsensusMsg& m);
  // ConsensusMsg is best effort (see qos.cpp): a thread sends the last two messages again every
  // kResendPeriod for as long as the agent runs, whatever it is waiting for (a neighbour may
  // still lack this agent's last message while this agent already waits for its waypoint). Two
  // suffice: a neighbour is at most one exchange behind (it cannot finish exchange n+1 without
  // this agent's message n+1, sent only after n).
  void ResendLoop();
  bool Publishes() const;
  bool took_over_ = false;
  bool identifiable_ = true;  // the share's verdict at the last step (logged when it changes)
  Node& node_;
  int id_;
  AgentRef me_;
  std::vector<int> ids_;  // global agent id of each slot of the formation
  CommGraph graph_;
  ConsensusShare share_;
  PeerWatch watch_;         // by slot: only neighbours are heard or lost
  int neighbour_timeouts_;  // step_budget::NeighbourTimeouts of the mission's graph (the take-over wait's degree too)
  int live_ = 0;            // agents of the formation believed alive (min over what neighbours report)
  // Real time: neighbour messages expected (of neighbours not lost) and missed (deadline passed),
  // and each neighbour's misses in a row (by neighbour index).
  long long expected_ = 0, missed_ = 0;
  std::vector<int> missed_in_row_;
  std::chrono::system_clock::time_point exchange_due_{};  // real time: the exchange under way's deadline
  std::unique_ptr<Writer<wire::ConsensusMsg>> out_;
  std::mutex sent_mutex_;
  std::condition_variable stop_cv_;
  bool stop_ = false;                     // under sent_mutex_
  std::vector<wire::ConsensusMsg> sent_;  // the last two sent, oldest first (under sent_mutex_)
  std::thread resender_;                  // last member: started after, joined before the rest
  std::unique_ptr<Reader<wire::ConsensusMsg>> in_;
  std::unique_ptr<Writer<wire::CenterEstimate>> est_;
  std::unique_ptr<Writer<wire::Parameters>> par_;
  std::unique_ptr<Reader<wire::MapProbe>> probe_;
  std::unique_ptr<Reader<wire::Parameters>> rejoin_par_;  // until the formation's theta-hat is adopted
  int rejoined_at_ = -1;
  void AdoptFormationTheta(int k);
  std::unique_ptr<FormationPlanner> shadow_;
  wire::MapProbe last_probe_;
  std::vector<Eigen::Vector2d> shadow_wps_;
  std::vector<std::string> terms_;
};

}  // namespace coplan
