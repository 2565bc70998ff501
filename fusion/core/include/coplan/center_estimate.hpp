// What the cooperative filter publishes for a formation centre (and its smoother for the
// identifier): the local quadratic at two consecutive steps with their joint covariance.
#pragma once
#include <Eigen/Dense>

#include "coplan/terms.hpp"

namespace coplan {

struct CenterEstimate {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // r_c^k, m
  // Local quadratic at (r_c^k, k) and at (r_c^k, k-1), with covariances.
  Eigen::Matrix<double, 6, 1> q_now = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> q_prev = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 12, 12> cov = Eigen::Matrix<double, 12, 12>::Zero();
  double z_t = 0;  // dz/dt at (r_c^k, k), units/s
  double z_t_std = 0;
  int step = 0;           // filter step this estimate belongs to
  double shift_m = 0;     // |r_c^k - r_c^{k-1}|, m (0 when the formation held still)
  bool has_prev = false;  // false at the first step
  LocalState Now() const;
  LocalState Prev() const;
};

}  // namespace coplan
