#include "coplan/planner_config.hpp"

#include <algorithm>
#include <cmath>

#include "coplan/layout_config.hpp"
#include "coplan/scenario.hpp"
#include "coplan/scenario_defaults.hpp"

namespace coplan {

namespace {

MotionLaw LawOf(const std::string& law) {
  return law == "descend"       ? MotionLaw::kDescend
         : law == "lawnmower"   ? MotionLaw::kLawnmower
         : law == "random_walk" ? MotionLaw::kRandomWalk
         : law == "info"        ? MotionLaw::kInfo
                                : MotionLaw::kAscend;
}

PlannerOptions MapPlanner(const config::Scenario& s, const MissionLayout& lo) {
  // The spin of a formation's slots takes its share of the agents' speed.
  double max_spin_speed = 0.0;
  for (const auto& f : lo.formations)
    max_spin_speed = std::max(max_spin_speed, std::abs(f.spin_rad_per_step) * FormationController(f.offsets).radius());
  const auto& pl = s.planner();
  PlannerOptions o;
  o.law = LawOf(PlannerLaw(s));
  o.random_walk_turn_rad = pl.random_walk_turn_rad();
  o.info_reach_m = pl.info_reach_m();
  o.gain_x = pl.gain_x();
  o.gain_y = pl.gain_y();
  o.max_step_m = pl.max_step_m() > 0 ? pl.max_step_m() : 0.9 * lo.agent_speed_m_s * lo.ts_s - max_spin_speed;
  o.min_step_m = std::min(pl.min_step_m(), std::max(o.max_step_m, 0.0));
  o.lx_m = s.domain().lx_m();
  o.ly_m = s.domain().ly_m();
  o.margin_m = pl.margin_m();
  o.lawnmower_spacing_m = pl.lawnmower_spacing_m();
  o.dwell = PlannerDwell(s);
  return o;
}

}  // namespace

void ValidatePlannerKeys(const config::Scenario& s) {
  if (PlannerLaw(s) == "info" && s.estimator().kind() != "ensemble")
    FailKey("planner.law", "info needs estimator.kind = ensemble (the ensemble's uncertainty chooses the path)");
  const MissionLayout lo = ToMissionLayout(s);
  const PlannerOptions planner = MapPlanner(s, lo);
  for (size_t i = 0; i < lo.formations.size(); ++i) {
    const std::string key = "formations[" + std::to_string(i) + "]";
    std::string why;
    PlannerOptions po = planner;
    po.formation_radius_m = FormationController(lo.formations[i].offsets).radius();
    if (po.max_step_m <= 0)
      FailKey(key + ".spin_rad_per_step",
              "the formation spin uses the whole speed budget (planner.max_step_m would be <= 0): lower "
              "formations.spin_rad_per_step or raise agent.speed_m_s");
    if (!po.IsValid(&why)) FailKey(key, why + " (planner.margin_m, formations.radius_m)");
  }
}

PlannerOptions PlannerOptionsFor(const config::Scenario& s) {
  ValidatePlannerKeys(s);
  return MapPlanner(s, ToMissionLayout(s));
}

}  // namespace coplan
