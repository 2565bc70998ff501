// The whole sensing-motion co-planning loop in one process, in the order of the lockstep
// protocol (docs/ARCHITECTURE.md section 3), so that a run over DDS can reproduce it exactly:
//   1. agents at r_i^k measure;  2-4. the mission pipeline (mission_pipeline.hpp): fusion, map,
//   plan;  5. agents move for ts.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coplan/field_source.hpp"
#include "coplan/mission_pipeline.hpp"
#include "coplan/sensor.hpp"

namespace coplan {

class ClosedLoop {
 public:
  // truth: sampled by the agents; scoring: the field the map is scored against (may be the same
  // object or null = no scoring).
  ClosedLoop(const LoopOptions& o, FieldSource* truth, FieldSource* scoring);
  // Runs every step, calling on_row for each formation's row; before_advance(k, t), if set, is
  // called after the map was scored and probed at step k, before injection (observer() and
  // truth_grid() then show step k).
  void Run(const std::function<void(const TraceRow&)>& on_row,
           const std::function<void(int, double)>& before_advance = nullptr);
  const std::vector<double>& truth_grid() const { return mapper().truth_grid(); }
  const std::vector<CenterEstimate>& estimates() const { return pipeline_.estimates(); }
  const GlobalObserver& observer() const { return mapper().observer(); }
  // The map of the estimator in use at the step shown (observer grid), and its per-node std
  // (empty for the paper's observer, which has none).
  const std::vector<double>& map_values() const { return mapper().map(); }
  const std::vector<double>& map_std() const { return mapper().map_std(); }
  const EnsembleEstimator* ensemble() const { return mapper().ensemble(); }
  const SourceEstimator* source() const { return mapper().source(); }
  const MapperStage& mapper() const { return pipeline_.mapper(); }
  const MissionPipeline& pipeline() const { return pipeline_; }
  const HoldoutTally& holdout() const { return mapper().holdout(); }
  const Rls& rls(size_t f) const { return pipeline_.fusion(f).rls(); }
  const CooperativeKf& kf(size_t f) const { return pipeline_.fusion(f).kf(); }
  // Largest disagreement of z between the shares of formation f (0 for a central filter).
  double max_disagreement(size_t f) const;
  // Fused theta-hat of the formations (what the map uses); robust_cov, if set, gets its covariance
  // robust to correlated identifier rows (Rls::robust_covariance). With an estimator fed the
  // raw readings (ensemble, source): its theta and covariance.
  ThetaVec FusedTheta(ThetaMat* robust_cov = nullptr) const { return pipeline_.FusedTheta(robust_cov); }
  // Agent positions of formation f (current).
  const std::vector<Eigen::Vector2d>& agents(size_t f) const { return agents_[f]; }

 private:
  LoopOptions o_;
  FieldSource* truth_;
  FieldSource* scoring_;
  MissionPipeline pipeline_;
  std::vector<std::vector<Eigen::Vector2d>> agents_;
  std::vector<std::vector<SimulatedSensor>> sensors_;
};

}  // namespace coplan
