// Motion planning for a formation (You & Wu, eq. 11-12) and formation control.
//   r_c^{k+1} = r_c^k - s K e e_r,  e = z-hat - z-bar,  e_r = grad z-hat - grad z-bar  at r_c^k
// s = +1 ("descend", as printed: descends e^2/2 and makes the motion term of the Lyapunov
// difference (14) non-positive) or s = -1 ("ascend": toward larger error, as the text says).
// The step is clamped to max_step; when it is shorter than min_step the formation does not
// stall: it climbs the estimated field gradient (toward signal) or keeps its last heading.
// The centre is kept inside the domain shrunk by the formation radius and a margin.
// With dwell, every other call holds the centre still where the last move sent it (the law is
// not evaluated then).
#pragma once
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace coplan {

// kRandomWalk (a baseline): steps of max_step_m whose heading turns by a Gaussian angle of
// random_walk_turn_rad each step (seeded), reflected off the domain box.
// kInfo (motion chosen for information, with the ensemble estimator): straight toward
// PlannerInput::info_target, the point within reach where the estimator predicts the most
// uncertain reading (EnsembleEstimator::InfoTarget), at max_step; never stalls (keeps heading
// at min_step once there or without a target).
enum class MotionLaw { kDescend, kAscend, kLawnmower, kRandomWalk, kInfo };

struct PlannerOptions {
  MotionLaw law = MotionLaw::kAscend;
  double gain_x = 2e-7, gain_y = 2e-7;  // K, m per (units^2/m)
  double max_step_m = 0.045;            // per step (<= agent speed limit * ts)
  double min_step_m = 0.02;             // never-stall floor per step
  double lx_m = 3.5, ly_m = 3.5;        // domain
  double margin_m = 0.1;                // kept from the boundary, beyond the formation radius
  double formation_radius_m = 0.3;      // largest slot offset norm
  double lawnmower_spacing_m = 0.5;     // lane spacing of the lawnmower baseline
  // Hold the formation still every other step (sense, then move): gives the identifier rows
  // where z(r_c, k) - z(r_c, k-1) needs no gradient estimate. Halves the mean speed.
  bool dwell = true;
  double random_walk_turn_rad = 0.6;  // std of the heading change per step (random walk)
  double info_reach_m = 1.0;          // info: distance discount length of the target search
  uint64_t seed = 1;                  // random walk draws
  bool IsValid(std::string* error) const;
};

struct PlannerInput {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // r_c^k, m
  double z_hat = 0;                                  // filter estimate at r_c^k
  Eigen::Vector2d grad_hat = Eigen::Vector2d::Zero();
  double z_bar = 0;  // map probe at r_c^k (before injection)
  Eigen::Vector2d grad_bar = Eigen::Vector2d::Zero();
  bool has_info_target = false;  // kInfo: where to go next
  Eigen::Vector2d info_target = Eigen::Vector2d::Zero();
};

struct PlannerStep {
  Eigen::Vector2d next_center = Eigen::Vector2d::Zero();
  Eigen::Vector2d law_step = Eigen::Vector2d::Zero();  // -s K e e_r before clamping
  bool stall_rule = false;                             // the never-stall rule chose the step
  bool clamped = false;                                // step length or domain clamp applied
};

class Planner {
 public:
  explicit Planner(const PlannerOptions& o);
  PlannerStep Plan(const PlannerInput& in);
  // Allowed box for the centre.
  Eigen::Vector2d lower() const;
  Eigen::Vector2d upper() const;

 private:
  Eigen::Vector2d ClampToDomain(const Eigen::Vector2d& p) const;
  PlannerStep Lawnmower(const PlannerInput& in);
  PlannerStep RandomWalk(const PlannerInput& in);
  PlannerStep Info(const PlannerInput& in);
  PlannerStep Move(const PlannerInput& in);
  PlannerOptions o_;
  Eigen::Vector2d heading_ = Eigen::Vector2d(1.0, 0.0);
  // Lawnmower state.
  std::vector<Eigen::Vector2d> path_;
  size_t leg_ = 0;
  long long calls_ = 0;
  // Where the last move sent the formation (the dwell holds it there).
  bool has_target_ = false;
  Eigen::Vector2d target_ = Eigen::Vector2d::Zero();
  std::mt19937_64 rng_;
};

// A formation measured within this of where it was sent holds where it is measured (simulated
// agents: the same point to rounding); one farther off (robots on their way) holds where it was
// sent, so that a robot that lags is not called back to where it was measured mid-move.
constexpr double kAtTargetM = 1e-9;

// The options of formation f's planner in a run seeded `seed` (each formation its own draws).
PlannerOptions ForFormation(PlannerOptions o, uint64_t seed, int f);

// Formation control: slot offsets around the centre, agents assigned to slots.
class FormationController {
 public:
  explicit FormationController(std::vector<Eigen::Vector2d> offsets) : offsets_(std::move(offsets)) {}
  // Assigns agents to slots minimising the summed squared distance (exhaustive for N <= 8,
  // greedy above), given the initial positions and centre.
  void Assign(const std::vector<Eigen::Vector2d>& positions, const Eigen::Vector2d& center);
  // Slot of `agent` around `center`, the slot pattern rotated by `angle_rad` (a spinning
  // formation makes the whole local quadratic observable with few agents).
  Eigen::Vector2d Waypoint(size_t agent, const Eigen::Vector2d& center, double angle_rad = 0.0) const {
    const Eigen::Vector2d& o = offsets_[slot_.empty() ? agent : slot_[agent]];
    const double c = std::cos(angle_rad), s = std::sin(angle_rad);
    return center + Eigen::Vector2d(c * o.x() - s * o.y(), s * o.x() + c * o.y());
  }
  const std::vector<int>& slots() const { return slot_; }
  double radius() const;

 private:
  std::vector<Eigen::Vector2d> offsets_;
  std::vector<int> slot_;
};

// Single-integrator agent with a speed limit: moves toward the waypoint for ts.
Eigen::Vector2d MoveToward(const Eigen::Vector2d& from, const Eigen::Vector2d& to, double max_speed_m_s, double ts_s);

}  // namespace coplan
