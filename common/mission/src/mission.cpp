#include "coplan/mission.hpp"

#include <algorithm>
#include <stdexcept>

#include "coplan/consensus_fusion.hpp"
#include "coplan/invalid.hpp"

namespace coplan {

bool LoopOptions::IsValid(std::string* error) const {
  if (!(ts_s > 0)) return Invalid(error, "ts must be > 0");
  if (steps < 1) return Invalid(error, "steps must be >= 1");
  if (formations.empty()) return Invalid(error, "at least one formation is needed");
  if (terms.empty()) return Invalid(error, "at least one term is needed");
  if (!theta_truth.empty() && theta_truth.size() != terms.size())
    return Invalid(error, "theta_truth needs one value per term");
  std::string why;
  if (!kf.IsValid(&why)) return Invalid(error, "fusion: " + why);
  if (!rls.IsValid(terms.size(), &why)) return Invalid(error, "rls: " + why);
  if (!observer.IsValid(&why)) return Invalid(error, "observer: " + why);
  if (!planner.IsValid(&why)) return Invalid(error, "planner: " + why);
  if (planner.law == MotionLaw::kInfo && estimator != EstimatorKind::kEnsemble)
    return Invalid(error, "planner law info needs the ensemble estimator (its uncertainty picks the path)");
  if (estimator == EstimatorKind::kEnsemble && !ensemble.IsValid(&why)) return Invalid(error, "ensemble: " + why);
  if (estimator == EstimatorKind::kSource && !source.IsValid(&why)) return Invalid(error, "source: " + why);
  if (consensus) {
    if (consensus_iterations < 1) return Invalid(error, "consensus needs at least one iteration per exchange");
    for (const auto& f : formations)
      if (f.spin_rad_per_step != 0)
        return Invalid(error, "consensus: a spinning formation is not supported (the shares use fixed slot offsets)");
    for (const auto& f : formations) {
      CommGraph g;
      if (!CommGraph::Parse(graph, static_cast<int>(f.offsets.size()), &g, &why)) return Invalid(error, why);
    }
  }
  return true;
}

const LoopOptions& RequireValid(const LoopOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("mission options: " + why);
  return o;
}

size_t MaxConsensusDegree(const LoopOptions& o) {
  size_t degree = 0;
  for (size_t f = 0; o.consensus && f < o.formations.size(); ++f) {
    CommGraph g;
    std::string why;
    if (!CommGraph::Parse(o.graph, static_cast<int>(o.formations[f].offsets.size()), &g, &why)) continue;
    for (int i = 0; i < g.size(); ++i) degree = std::max(degree, g.neighbours(i).size());
  }
  return degree;
}

MapperStageOptions MapperStageFor(const LoopOptions& o) {
  MapperStageOptions m;
  m.observer = o.observer;
  m.terms = o.terms;
  m.ensemble = o.estimator == EstimatorKind::kEnsemble;
  m.ensemble_options = o.ensemble;
  m.source = o.estimator == EstimatorKind::kSource;
  m.source_options = o.source;
  m.info_targets = o.planner.law == MotionLaw::kInfo;
  m.info_reach_m = o.planner.info_reach_m;
  return m;
}

std::vector<Eigen::Vector2d> InitialPositions(const FormationSpec& f) {
  std::vector<Eigen::Vector2d> p;
  for (const auto& d : f.offsets) p.push_back(f.start_center + d);
  return p;
}

std::vector<AgentRef> AgentLayout(const LoopOptions& lo) {
  std::vector<AgentRef> out;
  for (size_t f = 0; f < lo.formations.size(); ++f)
    for (size_t i = 0; i < lo.formations[f].offsets.size(); ++i)
      out.push_back({static_cast<int>(f), static_cast<int>(i)});
  return out;
}

std::vector<int> AgentsOf(const LoopOptions& lo, int formation) {
  std::vector<int> ids;
  const auto layout = AgentLayout(lo);
  for (size_t a = 0; a < layout.size(); ++a)
    if (layout[a].formation == formation) ids.push_back(static_cast<int>(a));
  return ids;
}

}  // namespace coplan
