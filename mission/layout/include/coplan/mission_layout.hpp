// The mission's layout: what every process of a mission knows, whatever its role. The step
// clock (ts, steps), the seed, the model's terms, the formations and their slots, how the
// agents fuse (central or consensus over a graph) and which estimator maps. No role's options:
// a process adds its own role's (mapped in the role's config folder), and the in-process loop
// holds them all (LoopOptions, mission.hpp). One row of the trace every run writes.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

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

struct MissionLayout {
  double ts_s = 1.0;
  int steps = 575;
  uint64_t seed = 1;
  double agent_speed_m_s = 0.05;
  std::vector<Term> terms = {Term::kLap};
  std::vector<double> theta_truth;  // per term; empty = unknown (no Lyapunov/theta error)
  std::vector<FormationSpec> formations;
  // Fusion: one central filter per formation, or one share per agent in consensus over graph
  // ("all", "ring", "line" or an edge list, within each formation) with consensus_iterations.
  bool consensus = false;
  std::string graph = "all";
  int consensus_iterations = 3;
  EstimatorKind estimator = EstimatorKind::kPaper;
  // No central node with the ensemble (fusion.mode = consensus, estimator.kind = ensemble):
  // every agent runs the whole mission pipeline on every agent's readings (its replica), and
  // plans its formation from it; no fusion, mapper or planner process. consensus is false then:
  // it means the paper pipeline's consensus shares. The result is the central run's.
  bool replicated = false;
  // The layout's own consistency (clock, formations, terms, the consensus graph of each formation).
  bool IsValid(std::string* error) const;
};

// One row of the trace every run writes (trace.csv).
struct TraceRow {
  int step = 0;
  double t_s = 0;
  int formation = 0;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double z_hat = 0, z_bar = 0, error = 0;
  double rmse = 0, rmse_rel = 0;  // rmse_rel NaN where the truth was empty (below)
  bool truth_empty = false;       // the truth had no excess to score against (MapScore::empty_truth)
  std::vector<double> theta;      // this formation's theta-hat(k)
  double lyapunov = 0;            // V = (e^2 + dTheta' R^-1 dTheta)/2 when the truth is known
  double lyapunov_motion = 0;     // first-order motion term of (14): e e_r . (r^{k+1} - r^k)
};

// The largest degree of the consensus graph over the formations (0 without consensus, or for a
// graph that does not parse: IsValid reports it).
size_t MaxConsensusDegree(const MissionLayout& o);

// Initial agent positions of a formation (slot order).
std::vector<Eigen::Vector2d> InitialPositions(const FormationSpec& f);

// Which formation and slot each global agent id is (ids count formations in order).
struct AgentRef {
  int formation = 0, slot = 0;
};
std::vector<AgentRef> AgentLayout(const MissionLayout& lo);
std::vector<int> AgentsOf(const MissionLayout& lo, int formation);

}  // namespace coplan
