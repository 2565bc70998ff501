// The planner stage for one formation (what coplan-planner runs and coplan-sim runs
// in-process): motion law on the centre, then the slot waypoints of every agent.
#pragma once
#include <vector>

#include "coplan/cooperative_kf.hpp"
#include "coplan/planner.hpp"

namespace coplan {

// The motion law's inputs from the filter estimate and the map probe at r_c^k.
inline PlannerInput ToPlannerInput(const CenterEstimate& e, double z_bar, const Eigen::Vector2d& grad_bar) {
  PlannerInput in;
  in.center = e.center;
  in.z_hat = e.q_now(0);
  in.grad_hat = e.q_now.segment<2>(1);
  in.z_bar = z_bar;
  in.grad_bar = grad_bar;
  return in;
}

class FormationPlanner {
 public:
  // offsets: slot pattern; start: the agents' initial positions (for slot assignment).
  FormationPlanner(const PlannerOptions& o, const std::vector<Eigen::Vector2d>& offsets,
                   const Eigen::Vector2d& start_center, double spin_rad_per_step)
      : controller_(offsets), planner_(WithRadius(o, controller_.radius())), spin_(spin_rad_per_step) {
    std::vector<Eigen::Vector2d> pos;
    for (const auto& d : offsets) pos.push_back(start_center + d);
    controller_.Assign(pos, start_center);
  }
  // Plans step k -> k+1 and fills one waypoint per agent (slot order).
  PlannerStep Plan(int k, const PlannerInput& in, std::vector<Eigen::Vector2d>* waypoints) {
    const PlannerStep s = planner_.Plan(in);
    waypoints->resize(controller_.slots().size());
    for (size_t i = 0; i < waypoints->size(); ++i)
      (*waypoints)[i] = controller_.Waypoint(i, s.next_center, spin_ * (k + 1));
    return s;
  }

 private:
  static PlannerOptions WithRadius(PlannerOptions o, double r) {
    o.formation_radius_m = r;
    return o;
  }
  FormationController controller_;
  Planner planner_;
  double spin_;
};

}  // namespace coplan
