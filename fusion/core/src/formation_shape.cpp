#include "coplan/formation_shape.hpp"

#include <cmath>
#include <limits>

namespace coplan {

ShapeFilter::ShapeFilter(double q_m, double spin_rad_per_step) : q_m_(q_m) {
  turn_ << std::cos(spin_rad_per_step), -std::sin(spin_rad_per_step), std::sin(spin_rad_per_step),
      std::cos(spin_rad_per_step);
}

void ShapeFilter::Apply(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& position_std,
                        std::vector<Eigen::Vector2d>* out, std::vector<double>* out_std) {
  *out = positions;
  out_std->assign(positions.size(), 0.0);
  for (size_t i = 0; i < positions.size() && i < position_std.size(); ++i) (*out_std)[i] = position_std[i];
  if (!on()) return;
  // The centre as the cooperative filter takes it: the mean of the finite positions.
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double centre_var = 0;
  int n = 0;
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!positions[i].allFinite()) continue;
    c += positions[i];
    ++n;
    const double s = i < position_std.size() ? position_std[i] : 0.0;
    if (s > 0 && std::isfinite(s)) centre_var += s * s;
  }
  if (n == 0) return;
  c /= n;
  centre_var /= static_cast<double>(n) * n;
  slots_.resize(positions.size());
  // Filtered, the offsets no longer sum to zero as measured: the reported agents give that sum
  // back (exact ones stay as they are), so the centre is the reported one.
  Eigen::Vector2d excess = Eigen::Vector2d::Zero();
  int reported = 0;
  for (size_t i = 0; i < positions.size(); ++i) {
    Slot& slot = slots_[i];
    if (slot.valid) {  // predict: the pattern turns, the offset walks
      slot.offset = turn_ * slot.offset;
      slot.var += q_m_ * q_m_;
    }
    if (!positions[i].allFinite()) continue;
    const double s = i < position_std.size() ? position_std[i] : 0.0;
    const bool noisy = s > 0 && std::isfinite(s);
    const Eigen::Vector2d measured = positions[i] - c;
    if (!noisy || !slot.valid) {
      slot = {measured, noisy ? s * s : 0.0, true};  // exact, or the first report
    } else {
      const double k = slot.var / (slot.var + s * s);
      slot.offset += k * (measured - slot.offset);
      slot.var *= 1 - k;
    }
    excess += slot.offset;
    if (noisy) ++reported;
  }
  if (reported == 0) return;
  excess /= reported;
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!positions[i].allFinite()) continue;
    const double s = i < position_std.size() ? position_std[i] : 0.0;
    if (!(s > 0 && std::isfinite(s))) continue;  // exact: as reported
    (*out)[i] = c + slots_[i].offset - excess;
    (*out_std)[i] = std::sqrt(slots_[i].var + centre_var);
  }
}

}  // namespace coplan
