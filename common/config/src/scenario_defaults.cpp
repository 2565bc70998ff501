#include "coplan/scenario_defaults.hpp"

#include <cmath>
#include <limits>

namespace coplan {

// planner.law with "auto" resolved: info for the ensemble estimator (motion chosen for what the
// ensemble is unsure of; measured over the scenario family, docs/BENCHMARKS.md), ascend else.
std::string PlannerLaw(const config::Scenario& s) {
  const std::string& law = s.planner().law();
  if (law != "auto") return law;
  return s.estimator().kind() == "ensemble" ? "info" : "ascend";
}

// planner.dwell and rls.stationary_rows_only unless set: the paper's identifier takes rows where
// the formation held still, so it dwells every other step; the ensemble and the source model
// (fed raw readings) need no such rows, and
// moving every step sees more of the plume (advection.json seeds 1..8: v error per component
// at most 9 % of |v| without dwell, 20 % with it).
bool PlannerDwell(const config::Scenario& s) {
  return s.planner().has_dwell() ? s.planner().dwell() : s.estimator().kind() == "paper";
}
bool StationaryRowsOnly(const config::Scenario& s) {
  return s.rls().has_stationary_rows_only() ? s.rls().stationary_rows_only() : PlannerDwell(s);
}

std::string ScoreMask(const config::Scenario& s) {
  if (s.score().has_mask()) return s.score().mask();
  return s.field().kind() == "sensor_grid" ? "hull" : "all";
}

std::vector<std::string> TermList(const config::Scenario& s) {
  std::vector<std::string> t(s.model().terms().begin(), s.model().terms().end());
  if (t.empty()) t.push_back("lap");
  return t;
}

std::vector<Eigen::Vector2d> FormationOffsets(const config::Formation& f) {
  std::vector<Eigen::Vector2d> off;
  if (f.offsets_size() == 0) {
    const double a = f.radius_m();
    off = {{0, 0}, {a, 0}, {-0.5 * a, 0.5 * std::sqrt(3.0) * a}, {-0.5 * a, -0.5 * std::sqrt(3.0) * a}};
  } else {
    for (const auto& o : f.offsets()) off.emplace_back(o.x_m(), o.y_m());
    // Offsets are about the centroid: r_c = mean(r_i).
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    for (const auto& o : off) m += o;
    m /= static_cast<double>(off.size());
    for (auto& o : off) o -= m;
  }
  return off;
}

std::vector<double> TruthTheta(const config::Scenario& s) {
  const auto& f = s.field();
  std::vector<double> th;
  const bool known = f.has_truth_known() ? f.truth_known() : (f.kind() == "pde" || f.kind() == "puff");
  if (!known) return std::vector<double>(TermList(s).size(), std::numeric_limits<double>::quiet_NaN());
  for (const auto& name : TermList(s)) {
    double v = std::numeric_limits<double>::quiet_NaN();
    if (name == "lap") v = f.diffusivity_m2_s();
    // v: the last of a schedule (field.wind), what the run ends in
    else if (name == "z_x") v = -(f.wind_size() > 0 ? f.wind(f.wind_size() - 1).vx_m_s() : f.vx_m_s());
    else if (name == "z_y") v = -(f.wind_size() > 0 ? f.wind(f.wind_size() - 1).vy_m_s() : f.vy_m_s());
    else if (name == "z") v = -f.decay_1_s();
    else v = 0.0;  // nonlinear terms are absent from the simulated fields
    th.push_back(v);
  }
  return th;
}

}  // namespace coplan
