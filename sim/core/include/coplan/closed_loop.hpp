// The whole sensing-motion co-planning loop in one process, in the order of the lockstep
// protocol (DESIGN.md section 2), so that a run over DDS can reproduce it exactly:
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

#include "coplan/cooperative_kf.hpp"
#include "coplan/field_source.hpp"
#include "coplan/observer.hpp"
#include "coplan/planner.hpp"
#include "coplan/rls.hpp"
#include "coplan/sensor.hpp"

namespace coplan {

struct FormationSpec {
  Eigen::Vector2d start_center = Eigen::Vector2d(0.8, 1.0);  // m
  std::vector<Eigen::Vector2d> offsets;                      // slot offsets about the centre, m
  double spin_rad_per_step = 0.0;                            // rotation of the slot pattern per step
};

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
  ObserverOptions observer;
  PlannerOptions planner;
  bool IsValid(std::string* error) const;
};

// Information-weighted fusion of several formations' theta-hat for the shared map.
void CombineParameters(const std::vector<const Rls*>& rls, ThetaVec* theta);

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

// Map scoring against a truth: RMSE over the grid, and relative to the RMS excess.
struct MapScore {
  double rmse = 0, rmse_rel = 0;
};
MapScore ScoreMap(const GridGeometry& g, const std::vector<double>& map, FieldSource* truth, double t_s,
                  std::vector<double>* scratch);

class ClosedLoop {
 public:
  // truth: sampled by the agents; scoring: the field the map is scored against (may be the same
  // object or null = no scoring).
  ClosedLoop(const LoopOptions& o, FieldSource* truth, FieldSource* scoring);
  // Runs every step, calling on_row for each formation's row.
  void Run(const std::function<void(const TraceRow&)>& on_row);
  const GlobalObserver& observer() const { return observer_; }
  const Rls& rls(size_t f) const { return *rls_[f]; }
  const CooperativeKf& kf(size_t f) const { return *kf_[f]; }
  // Agent positions of formation f (current).
  const std::vector<Eigen::Vector2d>& agents(size_t f) const { return agents_[f]; }

 private:
  LoopOptions o_;
  FieldSource* truth_;
  FieldSource* scoring_;
  GlobalObserver observer_;
  std::vector<std::unique_ptr<CooperativeKf>> kf_;
  std::vector<std::unique_ptr<Rls>> rls_;
  std::vector<std::unique_ptr<Planner>> planner_;
  std::vector<FormationController> formation_;
  std::vector<std::vector<Eigen::Vector2d>> agents_;
  std::vector<std::vector<SimulatedSensor>> sensors_;
  std::vector<double> truth_grid_;
};

}  // namespace coplan
