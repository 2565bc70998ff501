// Fixed-lag Rauch-Tung-Striebel smoothing of the cooperative filter for the identifier
// (cooperative_kf.hpp, (6)): a ring of the last L + 2 steps' filtered states and the
// predictions they made into the next step, and the smoothed pair of steps (j-1, j), j = k - L,
// with the lag-one smoothed cross-covariance C_{j-1} P^s_j.
#pragma once
#include <vector>

#include <Eigen/Dense>

#include "coplan/center_estimate.hpp"

namespace coplan {

class FixedLagSmoother {
 public:
  static constexpr int kStates = 9;
  using VecX = Eigen::Matrix<double, kStates, 1>;
  using MatX = Eigen::Matrix<double, kStates, kStates>;

  // lag: L steps (negative = 0, the filtered step j and j-1 smoothed by one step).
  explicit FixedLagSmoother(int lag);
  // Forgets every recorded step (the filter re-initialised).
  void Reset() { count_ = 0; }
  // Steps the smoother looks back over: L + 2.
  int window() const { return static_cast<int>(ring_.size()); }
  // Step k's filtered state at centre r_c^k, |r_c^k - r_c^{k-1}| = shift_m.
  void Filtered(int k, const VecX& x, const MatX& P, const Eigen::Vector2d& center, double shift_m);
  // The prediction step k made into step k+1: transition F, predicted mean and covariance.
  void Predicted(int k, const MatX& F, const VecX& x_pred, const MatX& P_pred);
  // After Filtered(k): the smoothed pair (j-1, j), j = k - L, as a CenterEstimate at r_c^j into
  // *out. False (out untouched) until L + 2 steps are recorded, or on a non-finite result.
  bool Smooth(int k, CenterEstimate* out) const;

 private:
  struct Step {
    VecX x, xpred_next;
    MatX P, Ppred_next, F_next;
    Eigen::Vector2d center;
    double shift_m = 0;
  };
  const Step& At(int k) const { return ring_[static_cast<size_t>(k) % ring_.size()]; }
  int lag_;
  std::vector<Step> ring_;
  int count_ = 0;
};

}  // namespace coplan
