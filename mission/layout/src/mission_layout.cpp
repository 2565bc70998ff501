#include "coplan/mission_layout.hpp"

#include <algorithm>

#include "coplan/comm_graph.hpp"
#include "coplan/invalid.hpp"

namespace coplan {

bool MissionLayout::IsValid(std::string* error) const {
  if (!(ts_s > 0)) return Invalid(error, "ts must be > 0");
  if (steps < 1) return Invalid(error, "steps must be >= 1");
  if (formations.empty()) return Invalid(error, "at least one formation is needed");
  if (terms.empty()) return Invalid(error, "at least one term is needed");
  if (!theta_truth.empty() && theta_truth.size() != terms.size())
    return Invalid(error, "theta_truth needs one value per term");
  if (!consensus) return true;
  std::string why;
  if (consensus_iterations < 1) return Invalid(error, "consensus needs at least one iteration per exchange");
  for (const auto& f : formations)
    if (f.spin_rad_per_step != 0)
      return Invalid(error, "consensus: a spinning formation is not supported (the shares use fixed slot offsets)");
  for (const auto& f : formations) {
    CommGraph g;
    if (!CommGraph::Parse(graph, static_cast<int>(f.offsets.size()), &g, &why)) return Invalid(error, why);
  }
  return true;
}

size_t MaxConsensusDegree(const MissionLayout& o) {
  size_t degree = 0;
  for (size_t f = 0; o.consensus && f < o.formations.size(); ++f) {
    CommGraph g;
    std::string why;
    if (!CommGraph::Parse(o.graph, static_cast<int>(o.formations[f].offsets.size()), &g, &why)) continue;
    for (int i = 0; i < g.size(); ++i) degree = std::max(degree, g.neighbours(i).size());
  }
  return degree;
}

std::vector<Eigen::Vector2d> InitialPositions(const FormationSpec& f) {
  std::vector<Eigen::Vector2d> p;
  for (const auto& d : f.offsets) p.push_back(f.start_center + d);
  return p;
}

std::vector<AgentRef> AgentLayout(const MissionLayout& lo) {
  std::vector<AgentRef> out;
  for (size_t f = 0; f < lo.formations.size(); ++f)
    for (size_t i = 0; i < lo.formations[f].offsets.size(); ++i)
      out.push_back({static_cast<int>(f), static_cast<int>(i)});
  return out;
}

std::vector<int> AgentsOf(const MissionLayout& lo, int formation) {
  std::vector<int> ids;
  const auto layout = AgentLayout(lo);
  for (size_t a = 0; a < layout.size(); ++a)
    if (layout[a].formation == formation) ids.push_back(static_cast<int>(a));
  return ids;
}

}  // namespace coplan
