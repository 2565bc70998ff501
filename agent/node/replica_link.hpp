// coplan-agent's replica of the whole estimator (the replicated ensemble: estimator.kind =
// ensemble with fusion.mode = consensus). Every agent reads every agent's Measurement, runs the
// mission pipeline (mission_pipeline.hpp: the same code as coplan-sim) on them in agent-id
// order, and takes its own waypoint from it: no fusion, mapper or planner process. In lockstep
// it waits for every live agent's reading, so that every replica is the central run's; in real
// time it takes what arrived by step_budget::kReplicaReadingsDue.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "coplan/mission_pipeline.hpp"
#include "coplan/node.hpp"
#include "coplan/peer_watch.hpp"
#include "coplan/pipeline_recorder.hpp"

namespace coplan {

class ReplicaLink {
 public:
  // out_dir: where the replica writes trace.csv, summary.json and map.nc (empty: nowhere);
  // truth (may be null): the field its map is scored against.
  ReplicaLink(Node& node, int agent_id, const std::string& out_dir, FieldSource* truth);
  // The peers before the first step: the other agents' Measurement writers.
  std::vector<PeerNeed> Needs(int agents);
  // Step k with this agent's own Measurement (as written): every agent's reading of step k into
  // the replica; returns this agent's waypoint of k+1.
  Eigen::Vector2d Step(int k, const wire::Measurement& own);
  // This agent fell behind (real time): step k runs on what is queued, without waiting.
  void Skip(int k);
  // Writes the replica's outputs and share_out (its final theta, std, counters) when set;
  // returns the exit status of its outputs (RunRecorder::Report).
  int Finish(const std::string& share_out, bool figures);

 private:
  void Collect(int k, const wire::Measurement* own, bool wait);
  void Put(const wire::Measurement& m);
  std::chrono::milliseconds ReadingWait(int k) const;
  void Run(int k);
  void WriteShare(const std::string& path) const;

  Node& node_;
  const MissionLayout& lo_;
  const int id_;
  const AgentRef me_;
  const LoopOptions options_;
  const std::vector<AgentRef> layout_;
  MissionPipeline pipeline_;
  FieldSource* truth_;
  std::unique_ptr<PipelineRecorder> rec_;
  std::unique_ptr<Reader<wire::Measurement>> meas_;
  PeerWatch watch_;  // every agent of the mission, by id
  std::vector<std::vector<Eigen::Vector2d>> pos_;  // per formation, slot order
  std::vector<std::vector<double>> val_;
  std::vector<Eigen::Vector2d> agents_;  // by id (the map's record)
  std::vector<char> have_;               // by id
  long long missing_ = 0, late_ = 0, skipped_ = 0;
  int steps_ = 0;
};

}  // namespace coplan
