#include "coplan/formation_fusion.hpp"

#include <algorithm>
#include <cmath>

namespace coplan {

namespace {

// The per-axis std of the centre (the mean of the finite positions) from the positions' stds.
double CentreStd(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& position_std) {
  double var = 0;
  int n = 0;
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!positions[i].allFinite()) continue;  // as the filter's centre: finite positions only
    ++n;
    if (i < position_std.size() && std::isfinite(position_std[i])) var += position_std[i] * position_std[i];
  }
  return n > 0 ? std::sqrt(var) / n : 0.0;
}

}  // namespace

void FormationFusion::Step(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& readings,
                           const std::vector<double>& position_std) {
  const bool reported = std::any_of(position_std.begin(), position_std.end(), [](double s) { return s > 0; });
  if (reported && shape_.on()) {
    shape_.Apply(positions, position_std, &shaped_, &shaped_std_);
    kf_.Step(shaped_, readings, shaped_std_);
  } else {
    kf_.Step(positions, readings, position_std);
  }
  const size_t n = centre_std_.size();
  const int k = kf_.estimate().step;
  if (!position_std.empty() && k >= 0)
    centre_std_[static_cast<size_t>(k) % n] = {k, CentreStd(positions, position_std)};
  if (!kf_.smoothed_valid() || !kf_.identifiable()) return;
  const CenterEstimate& e = kf_.smoothed();
  auto at = [&](int j) {
    if (j < 0) return 0.0;
    const std::pair<int, double>& s = centre_std_[static_cast<size_t>(j) % n];
    return s.first == j ? s.second : 0.0;
  };
  // The shift from j - 1 to j: the difference of two centres, each with its own noise.
  rls_.Update(e, ts_s_, std::hypot(at(e.step), at(e.step - 1)));
}

}  // namespace coplan
