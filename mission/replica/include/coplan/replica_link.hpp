// A replica of the whole estimator (the replicated ensemble: estimator.kind = ensemble with
// fusion.mode = consensus), in every coplan-agent and, as the mission's optional recorder (agent
// id kRecorder: it reads, maps and writes, and never publishes a digest nor is the reference),
// in coplan-mapper. Every agent reads every agent's Measurement, runs the
// mission pipeline (mission_pipeline.hpp: the same code as coplan-sim) on them in agent-id
// order, and takes its own waypoint from it: no fusion, mapper or planner process.
//
// Replicas that stay the same, or know they are not (docs/GUIDE.md, "No central node"):
//  - lockstep waits for every live agent's reading, so every replica is the central run's;
//  - real time takes what arrived by step_budget::kReplicaReadingsDue; a reading that comes
//    later, within kWindow steps, still counts: the replica goes back to its checkpoint after
//    the step before and replays the steps since, in canonical order;
//  - after each step every agent publishes a ReplicaDigest: its digest and the readings it used
//    over its last kWindow steps. The reference is the lowest agent still publishing; the others
//    conform to the readings it used (dropping one it lacked, taking one it had as soon as they
//    have it too: a reading it used that one lacks, that one asks for, and the reference sends
//    it again), so that replicas that differ come back to the same state, and say so;
//  - a step's agreement is judged kJudgeAge steps after it: every other agent's digest of it
//    equal to this one's, or not (counted, and the first disagreement said on stderr).
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "coplan/inbound.hpp"
#include "coplan/mission_pipeline.hpp"
#include "coplan/node.hpp"
#include "coplan/peer_watch.hpp"
#include "coplan/pipeline_recorder.hpp"

namespace coplan {

class ReplicaLink {
 public:
  // Steps a late reading still counts for (and the checkpoints kept): the step window's (a
  // reading older is refused on reception; at 20 steps a second, 0.8 s). A step's agreement is
  // judged as it leaves the window, its last replay done.
  static constexpr int kWindow = 16;
  static_assert(kWindow <= StepWindow{}.behind, "a late reading within the window must pass the step window");
  static constexpr int kJudgeAge = kWindow - 1;
  static constexpr int kRecorder = -1;  // the agent id of the recorder (coplan-mapper)
  // out_dir: where the replica writes trace.csv, summary.json and map.nc (empty: nowhere);
  // truth (may be null): the field its map is scored against.
  ReplicaLink(Node& node, int agent_id, const std::string& out_dir, FieldSource* truth);
  // The recorder's step k: every agent's reading of it into the replica.
  void Observe(int k) { Advance(k, nullptr, true); }
  // The peers before the first step: the other agents' Measurement and ReplicaDigest writers and readers.
  std::vector<PeerNeed> Needs(int agents);
  // Step k with this agent's own Measurement (as written): every agent's reading of step k into
  // the replica; returns this agent's waypoint of k+1.
  Eigen::Vector2d Step(int k, const wire::Measurement& own);
  // This agent fell behind (real time): step k runs on what is queued, without waiting.
  void Skip(int k);
  // A restarted agent (real time, --rejoin): asks the reference for the readings its replica
  // used (ReplicaDigest.wants_history) and replays them; returns the step after the last one
  // replayed, and in *pos this agent's last position in them (unchanged if none). Throws
  // when no history arrives within `wait`.
  int Rejoin(std::chrono::milliseconds wait, Eigen::Vector2d* pos);
  // Writes the replica's outputs and share_out (its final theta, std, counters) when set;
  // returns the exit status of its outputs (RunRecorder::Report).
  int Finish(const std::string& share_out, bool figures);

 private:
  // The readings of step k (and late ones of the window's earlier steps) into held_.
  struct Held {
    std::vector<Eigen::Vector2d> pos;  // by agent id
    std::vector<double> val;           // NaN: invalid
    std::vector<double> noise;         // the reading's noise std (a relayed copy says it again)
    std::vector<char> have, used;      // by agent id: received; assimilated at the step
    uint64_t digest = 0;               // of the replica after the step
  };
  // Step k: collect, resync, run, publish, judge the step leaving the window, prune.
  void Advance(int k, const wire::Measurement* own, bool wait);
  void Collect(int k, const wire::Measurement* own, bool wait);
  Held& Fresh(int k);  // held_[k], empty
  void Put(Held* h, const wire::Measurement& m);
  std::chrono::milliseconds ReadingWait(int k, const Held& h) const;
  // The readings to assimilate at step j: the reference's (when this agent has each of them),
  // else all this agent has; false when the reference used one this agent lacks.
  bool CanonicalSet(int j, std::vector<char>* set) const;
  // Back to the checkpoint before the earliest step whose readings should be others, and
  // replays the steps since (before step k runs).
  void Resync(int k);
  // Runs step j on the readings `set` of held_[j]; record: the step is live (trace, map).
  void Run(int j, const std::vector<char>& set, bool record);
  // Keeps the replica after step j as its checkpoint.
  void Keep(int j);
  // Late readings of the window's steps before k into held_.
  void TakeLate(int k);
  void ReadDigests();
  // Every peer heard lately has published step `last`, with this replica's digests over the window.
  bool AgreesWithEveryLivePeer(int last) const;
  int Reference(int k) const;
  void Publish(int k);
  void Judge(int j);
  void WriteShare(const std::string& path) const;
  // The reference: the readings it used, steps 0..last, to agent `to` (who asked).
  void SendHistory(int to, int last);
  // A step leaving the window: its readings as used, kept for a ReplicaHistory.
  void Freeze(int j, const Held& h);
  struct Used {
    int step, agent;
    double x, y, value, noise;
    bool valid;
  };
  std::vector<Used> frozen_;          // the used readings of the steps out of the window, in order
  std::map<int, int> history_asked_;  // agent -> the step its request was last answered at
  std::unique_ptr<Writer<wire::ReplicaHistory>> history_w_;
  std::unique_ptr<Reader<wire::ReplicaHistory>> history_r_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  int rejoined_at_ = -1;             // the step a restarted agent took up the mission at
  double back_in_agreement_s_ = -1;  // from its start to its first digest equal to the reference's
  long long histories_sent_ = 0;

  Node& node_;
  const MissionLayout& lo_;
  const int id_;
  const std::string who_;  // its lines on stderr begin so
  const AgentRef me_;
  const LoopOptions options_;
  const std::vector<AgentRef> layout_;
  MissionPipeline pipeline_;
  FieldSource* truth_;
  std::unique_ptr<PipelineRecorder> rec_;
  std::unique_ptr<Reader<wire::Measurement>> meas_;
  std::unique_ptr<Writer<wire::ReplicaDigest>> digest_w_;
  std::unique_ptr<Reader<wire::ReplicaDigest>> digest_r_;
  std::unique_ptr<Writer<wire::FieldMap>> map_w_;
  PeerWatch watch_;                                // every agent of the mission, by id
  std::map<int, Held> held_;                       // the window's steps
  std::map<int, MissionPipeline> after_;           // the replica after each step of the window
  std::map<int, wire::ReplicaDigest> peers_;       // every other agent's latest window
  std::vector<std::vector<Eigen::Vector2d>> pos_;  // the pipeline's input, per formation, slot order
  std::vector<std::vector<double>> val_;
  int words_ = 1;
  long long missing_ = 0, late_counted_ = 0, too_late_ = 0, skipped_ = 0;
  long long replays_ = 0, replayed_steps_ = 0, conform_waits_ = 0;
  long long agreed_ = 0, disagreed_ = 0, unjudged_ = 0;
  // Readings this agent lacks that the reference used (step, agent), asked for in its digest;
  // and those it sent again for others, with the step it did (sent again after kRelayAgain).
  std::vector<int32_t> wanted_;
  std::map<std::pair<int, int>, int> relayed_;
  static constexpr int kRelayAgain = 4;
  void Relay(int k);
  std::unique_ptr<Writer<wire::Measurement>> relay_w_;
  long long relayed_count_ = 0;
  int steps_ = 0, last_reference_ = -1;
};

}  // namespace coplan
