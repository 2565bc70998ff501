#include "coplan/formation_fusion.hpp"

#include <cmath>

namespace coplan {

double FormationFusion::CentreStd(const std::vector<Eigen::Vector2d>& positions,
                                  const std::vector<double>& position_std) {
  double var = 0;
  int n = 0;
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!positions[i].allFinite()) continue;  // as the filter's centre: finite positions only
    ++n;
    if (i < position_std.size() && std::isfinite(position_std[i])) var += position_std[i] * position_std[i];
  }
  return n > 0 ? std::sqrt(var) / n : 0.0;
}

void FormationFusion::Step(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& readings,
                           const std::vector<double>& position_std) {
  kf_.Step(positions, readings);
  if (!position_std.empty()) {
    centre_std_[kf_.estimate().step] = CentreStd(positions, position_std);
    while (static_cast<int>(centre_std_.size()) > kf_.options().smoother_lag + 2)
      centre_std_.erase(centre_std_.begin());
  }
  if (!kf_.smoothed_valid() || !kf_.identifiable()) return;
  const CenterEstimate& e = kf_.smoothed();
  auto at = [&](int j) {
    const auto it = centre_std_.find(j);
    return it == centre_std_.end() ? 0.0 : it->second;
  };
  // The shift from j - 1 to j: the difference of two centres, each with its own noise.
  rls_.Update(e, ts_s_, std::hypot(at(e.step), at(e.step - 1)));
}

}  // namespace coplan
