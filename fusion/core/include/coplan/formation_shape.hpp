// A formation's shape from its robots' noisy poses, for the cooperative filter.
//
// A robot's reported position is off by its pose noise at every step, independently. Given to the
// filter as it is, that noise moves the offsets the filter fits the field's quadratic to, and on
// the default formation (a centre agent and three at 120 degrees, whose readings cannot tell the
// gradient from the Hessian's anisotropy in one snapshot) it lends the filter information it does
// not have: measured on coplan-sim with 1 cm of pose noise on the same path (docs/NOTES.md,
// "Robots and the paper's D-hat"), noise across the ring's radii biases the identified D by -12 %,
// along them by +2 %, on the centre agent alone by -5 %.
//
// The shape a formation keeps changes slowly (the planner commands one pattern, rotated by its
// spin), so each agent's offset from the formation's centre is filtered as a random walk of
// q_m per step, rotated by the spin, and updated with the offset as reported (variance: the
// pose's). The centre stays the reported positions' mean (the filter's centre and the
// identifier's held-still test are unchanged; the centre's own noise costs D-hat about 4 % on the
// same path, which this does not remove), and each position's std becomes that of its filtered
// offset and of the centre together.
// Exact positions (std 0: simulated agents) pass through unchanged, bit for bit.
#pragma once
#include <vector>

#include <Eigen/Dense>

namespace coplan {

class ShapeFilter {
 public:
  // q_m: the random walk of an offset per step, m (0: off, every position as reported);
  // spin_rad_per_step: the rotation of the formation's pattern per step (FormationSpec).
  ShapeFilter(double q_m, double spin_rad_per_step);
  // One step: the positions (NaN: not reported) and their per-axis stds (empty or 0: exact).
  // On return *out and *out_std hold the positions and stds to give the filter (sizes of positions).
  void Apply(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& position_std,
             std::vector<Eigen::Vector2d>* out, std::vector<double>* out_std);
  bool on() const { return q_m_ > 0; }

 private:
  struct Slot {
    Eigen::Vector2d offset = Eigen::Vector2d::Zero();
    double var = 0;  // per axis, m^2
    bool valid = false;
  };
  double q_m_;
  Eigen::Matrix2d turn_;
  std::vector<Slot> slots_;
};

}  // namespace coplan
