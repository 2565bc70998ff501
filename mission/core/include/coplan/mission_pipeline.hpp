// The mission's estimation and planning of one step, from every agent's reading of step k to
// every agent's waypoint of k+1: steps 2-4 of the lockstep protocol (docs/ARCHITECTURE.md
// section 3) for every formation, in one object. coplan-sim runs it between its simulated
// sensors and its agents' motion; every agent of a replicated mission (estimator.kind =
// ensemble with fusion.mode = consensus) runs its own copy of it, fed the readings it received,
// so that its replica is the central run's when it received what the central run had.
//   2. fusion: each formation's cooperative KF step + RLS update -> CenterEstimate(k), theta(k);
//   3. map: probe z-bar at each centre (before injection), score, inject / assimilate, advance;
//   4. plan: each formation's next centre and its agents' waypoints.
#pragma once
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "coplan/field_source.hpp"
#include "coplan/formation_fusion.hpp"
#include "coplan/formation_planner.hpp"
#include "coplan/mapper_stage.hpp"
#include "coplan/mission.hpp"

namespace coplan {

class MissionPipeline {
 public:
  explicit MissionPipeline(const LoopOptions& o);
  // A copy of the whole pipeline, every stage's state and random streams included (a replica's
  // checkpoint): stepped on the same readings, the copy and the original stay equal to the bit.
  MissionPipeline(const MissionPipeline& o);
  MissionPipeline& operator=(const MissionPipeline& o);
  // Step k: positions[f][i] and readings[f][i] of agent i of formation f (a NaN reading is
  // missing: the filter and the raw-reading estimators leave it out). scoring (may be null) is
  // the field the map is scored against; before_advance(k, t), if set, is called once the map
  // of step k was scored and probed, before its ingestion. rows() and waypoints() then hold the
  // step's trace rows and each formation's waypoints of k+1 (slot order).
  void Step(int k, const std::vector<std::vector<Eigen::Vector2d>>& positions,
            const std::vector<std::vector<double>>& readings, FieldSource* scoring,
            const std::function<void(int, double)>& before_advance = nullptr);
  const std::vector<TraceRow>& rows() const { return rows_; }
  const std::vector<std::vector<Eigen::Vector2d>>& waypoints() const { return waypoints_; }

  const MapperStage& mapper() const { return mapper_; }
  // The held-out sensors' tally as scored live (a replica's replay of past steps keeps it).
  void KeepHoldout(const HoldoutTally& h) { mapper_.KeepHoldout(h); }
  const std::vector<CenterEstimate>& estimates() const { return estimates_; }
  const FusionStage& fusion(size_t f) const { return *fusion_[f]; }
  size_t formations() const { return fusion_.size(); }
  // Fused theta-hat of the formations (what the map uses), as ClosedLoop::FusedTheta.
  ThetaVec FusedTheta(ThetaMat* robust_cov = nullptr) const;
  // A 64-bit digest of the state after the last step (FNV-1a over the bits of every number the
  // next steps depend on: the raw-reading estimator's state or the observer's map, every
  // formation's filter estimate and theta-hat, the planners' centres): equal replicas have equal
  // digests; replicas that assimilated different readings differ (but for a 2^-64 chance).
  uint64_t Digest() const;

 private:
  LoopOptions o_;
  MapperStage mapper_;
  std::vector<std::unique_ptr<FusionStage>> fusion_;
  std::vector<std::unique_ptr<FormationPlanner>> planner_;
  std::vector<CenterEstimate> estimates_;
  std::vector<ThetaVec> theta_;
  std::vector<ThetaMat> cov_;
  std::vector<FieldSample> probes_;
  std::vector<Eigen::Vector2d> targets_;
  std::vector<RawReading> raw_;
  std::vector<TraceRow> rows_;
  std::vector<std::vector<Eigen::Vector2d>> waypoints_;
};

}  // namespace coplan
