// The whole sensing-motion co-planning loop in one process, in the order of the lockstep
// protocol (docs/ARCHITECTURE.md section 3), so that a run over DDS can reproduce it exactly:
//   1. agents at r_i^k measure;  2. fusion: KF step + RLS update -> CenterEstimate(k), theta(k);
//   3. mapper: probe z-bar at each centre (before injection), score, inject, advance to k+1;
//   4. planner: next centre and waypoints;  5. agents move for ts.
#pragma once
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coplan/consensus_fusion.hpp"
#include "coplan/ensemble.hpp"
#include "coplan/field_source.hpp"
#include "coplan/formation_fusion.hpp"
#include "coplan/formation_planner.hpp"
#include "coplan/mapper_core.hpp"
#include "coplan/mapper_stage.hpp"
#include "coplan/sensor.hpp"

namespace coplan {

struct FormationSpec {
  Eigen::Vector2d start_center = Eigen::Vector2d(0.8, 1.0);  // m
  std::vector<Eigen::Vector2d> offsets;                      // slot offsets about the centre, m
  double spin_rad_per_step = 0.0;                            // rotation of the slot pattern per step
};

// Which estimator maps the field and identifies theta: the paper's pipeline (local derivatives
// at the formation centre -> RLS -> global observer), the joint state-parameter ensemble, or
// the parametric release model fitted to every reading (source).
enum class EstimatorKind { kPaper, kEnsemble, kSource };

struct LoopOptions {
  double ts_s = 1.0;
  int steps = 575;
  uint64_t seed = 1;
  double agent_speed_m_s = 0.05;
  SensorOptions sensor;
  std::vector<Term> terms = {Term::kLap};
  std::vector<double> theta_truth;  // per term; empty = unknown (no Lyapunov/theta error)
  std::vector<FormationSpec> formations;
  CooperativeKfOptions kf;
  RlsOptions rls;
  // Fusion: one central filter per formation, or one share per agent in consensus over graph
  // ("all", "ring", "line" or an edge list, within each formation) with consensus_iterations.
  bool consensus = false;
  std::string graph = "all";
  int consensus_iterations = 3;
  ObserverOptions observer;
  PlannerOptions planner;
  EstimatorKind estimator = EstimatorKind::kPaper;
  EnsembleOptions ensemble;  // estimator = kEnsemble
  SourceOptions source;      // estimator = kSource
  bool IsValid(std::string* error) const;
};

struct TraceRow {
  int step = 0;
  double t_s = 0;
  int formation = 0;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double z_hat = 0, z_bar = 0, error = 0;
  double rmse = 0, rmse_rel = 0;
  std::vector<double> theta;   // this formation's theta-hat(k)
  double lyapunov = 0;         // V = (e^2 + dTheta' R^-1 dTheta)/2 when the truth is known
  double lyapunov_motion = 0;  // first-order motion term of (14): e e_r . (r^{k+1} - r^k)
};

// The mapper stage's options of a mission.
MapperStageOptions MapperStageFor(const LoopOptions& o);

// Initial agent positions of a formation (slot order).
std::vector<Eigen::Vector2d> InitialPositions(const FormationSpec& f);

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
  const std::vector<double>& truth_grid() const { return mapper_.truth_grid(); }
  const std::vector<CenterEstimate>& estimates() const { return estimates_; }
  const GlobalObserver& observer() const { return mapper_.observer(); }
  // The map of the estimator in use at the step shown (observer grid), and its per-node std
  // (empty for the paper's observer, which has none).
  const std::vector<double>& map_values() const { return mapper_.map(); }
  const std::vector<double>& map_std() const { return mapper_.map_std(); }
  const EnsembleEstimator* ensemble() const { return mapper_.ensemble(); }
  const SourceEstimator* source() const { return mapper_.source(); }
  const MapperStage& mapper() const { return mapper_; }
  const HoldoutTally& holdout() const { return mapper_.holdout(); }
  const Rls& rls(size_t f) const { return fusion_[f]->rls(); }
  const CooperativeKf& kf(size_t f) const { return fusion_[f]->kf(); }
  // Largest disagreement of z between the shares of formation f (0 for a central filter).
  double max_disagreement(size_t f) const;
  // Fused theta-hat of the formations (what the map uses); robust_cov, if set, gets its covariance
  // robust to correlated identifier rows (Rls::robust_covariance). With an estimator fed the
  // raw readings (ensemble, source): its theta and covariance.
  ThetaVec FusedTheta(ThetaMat* robust_cov = nullptr) const;
  // Agent positions of formation f (current).
  const std::vector<Eigen::Vector2d>& agents(size_t f) const { return agents_[f]; }

 private:
  LoopOptions o_;
  FieldSource* truth_;
  FieldSource* scoring_;
  MapperStage mapper_;
  std::vector<std::unique_ptr<FusionStage>> fusion_;
  std::vector<std::unique_ptr<FormationPlanner>> planner_;
  std::vector<std::vector<Eigen::Vector2d>> agents_;
  std::vector<std::vector<SimulatedSensor>> sensors_;
  std::vector<CenterEstimate> estimates_;
};

}  // namespace coplan
