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

std::vector<std::pair<double, double>> PriorPlausibleRange(const config::Scenario& s) {
  const std::vector<std::string> terms = TermList(s);
  std::vector<std::pair<double, double>> out(terms.size(), {-INFINITY, INFINITY});
  const double k = kPlausibleSigmas;
  if (s.estimator().kind() == "ensemble") {
    const auto& e = s.estimator().ensemble();
    for (size_t i = 0; i < terms.size(); ++i) {
      if (terms[i] == "lap")
        out[i] = {e.d_median_m2_s() * std::exp(-k * e.d_log_std()), e.d_median_m2_s() * std::exp(k * e.d_log_std())};
      else if (terms[i] == "z_x" || terms[i] == "z_y") out[i] = {-k * e.v_std_m_s(), k * e.v_std_m_s()};
      else if (terms[i] == "z") out[i] = {-k * e.decay_std_1_s(), k * e.decay_std_1_s()};
    }
    return out;
  }
  const auto& m = s.model();
  for (size_t i = 0; i < terms.size(); ++i) {
    const int at = static_cast<int>(i);
    const double mean = at < m.prior_mean_size() ? m.prior_mean(at) : 0.0;
    const double std = at < m.prior_std_size() ? m.prior_std(at) : 1.0;
    out[i] = {mean - k * std, mean + k * std};
  }
  return out;
}

}  // namespace coplan
