// What a run of the mission pipeline writes, for coplan-sim and for every agent of a replicated
// mission alike (run_recorder.hpp's outputs): the map of each step before its ingestion, the
// trace rows, and the summary with the pipeline's counters.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "coplan/mission_pipeline.hpp"
#include "coplan/run_recorder.hpp"

namespace coplan {

class PipelineRecorder {
 public:
  PipelineRecorder(const config::Scenario& sc, const LoopOptions& lo, const std::string& out_dir,
                   const std::string& program, bool quiet);
  // The map of step k before its ingestion (MissionPipeline::Step's before_advance), with every
  // agent's position (agent-id order; NaN where unknown).
  void Map(const MissionPipeline& p, int k, double t_s, const std::vector<Eigen::Vector2d>& agents);
  // One trace row (formation 0's: with the progress line).
  void Row(const TraceRow& r);
  // Writes the outputs with the pipeline's counters and `extra`; returns the exit status
  // (RunRecorder::Report).
  int Finish(const MissionPipeline& p, const std::vector<std::pair<std::string, double>>& extra, bool figures);
  RunSummary& summary() { return rec_.summary(); }

 private:
  LoopOptions lo_;
  double ambient_;
  RunRecorder rec_;
  double map_min_;  // lowest map value less ambient over the run (an excess must stay >= 0)
};

}  // namespace coplan
