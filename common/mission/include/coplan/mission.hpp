// The mission: what a scenario configures, below every shell (config, io, the process nodes)
// and the in-process simulator alike. The options of each role's core, the formations and
// their slots, which estimator maps, and one row of the trace every run writes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coplan/cooperative_kf.hpp"
#include "coplan/ensemble.hpp"
#include "coplan/mapper_stage.hpp"
#include "coplan/observer.hpp"
#include "coplan/planner.hpp"
#include "coplan/rls.hpp"
#include "coplan/sensor.hpp"
#include "coplan/source_model.hpp"
#include "coplan/terms.hpp"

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

// o itself when valid; else throws std::invalid_argument with LoopOptions::IsValid's reason.
const LoopOptions& RequireValid(const LoopOptions& o);

// The largest degree of the consensus graph over the formations (0 without consensus, or for a
// graph that does not parse: IsValid reports it).
size_t MaxConsensusDegree(const LoopOptions& o);

// The mapper stage's options of a mission.
MapperStageOptions MapperStageFor(const LoopOptions& o);

// Initial agent positions of a formation (slot order).
std::vector<Eigen::Vector2d> InitialPositions(const FormationSpec& f);

// Which formation and slot each global agent id is (ids count formations in order).
struct AgentRef {
  int formation = 0, slot = 0;
};
std::vector<AgentRef> AgentLayout(const LoopOptions& lo);
std::vector<int> AgentsOf(const LoopOptions& lo, int formation);

}  // namespace coplan
