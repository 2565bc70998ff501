// The walled advection-diffusion-decay truth solved exactly: Gaussian releases at t = 0 and
// Gaussian continuous sources in the box [0,Lx] x [0,Ly] with the field held at ambient on the
// walls, constant D > 0, v and lambda. No time stepping and no grid: a value at any point and
// time, with its derivatives, from a truncated double sine series.
//
// With u = c - ambient and a = v / 2D, u = exp(a.(r - rc)) w turns
//   u_t = D lap u - v.grad u - lambda u + s
// into w_t = D lap w - k w + s exp(-a.(r - rc)), k = |v|^2 / 4D + lambda, with w = 0 on the walls.
// In the sines X_m(x) Y_n(y) (mu_mn = D ((m pi/Lx)^2 + (n pi/Ly)^2)) each mode is one ODE:
//   release of peak A:  c_mn(t) = A P_m Q_n exp(-(mu_mn + k) t)
//   source of rate q on [t0, t1):  c_mn(t) = q G_m H_n (exp(-kap (t - te)) - exp(-kap (t - t0))) / kap,
//   kap = mu_mn + k, te = min(t, t1), for t > t0,
// where P, Q, G, H are the sine coefficients of the Gaussians times exp(-a.(r - rc)) (separable).
#pragma once
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "coplan/field_source.hpp"

namespace coplan {

struct GaussianRelease {  // instantaneous at t = 0: peak excess at the centre
  double amplitude = 0.0;
  double x_m = 0, y_m = 0, sigma_m = 0.25;
};

struct ExactFieldOptions {
  double lx_m = 3.5, ly_m = 3.5;
  double diffusivity_m2_s = 0.004;
  double vx_m_s = 0.0, vy_m_s = 0.0, decay_1_s = 0.0;
  double ambient = 0.0;
  std::vector<GaussianRelease> releases;
  std::vector<ContinuousSource> sources;
  // The series' truncation error relative to the field's peak: the first sine mode left out of the
  // narrowest Gaussian's spectrum has relative amplitude exp(-(k sigma)^2 / 2) <= truncation
  // exp(-Pe), Pe = |ax| Lx + |ay| Ly (the weight exp(a.(r - rc)) amplifies w's error by up to exp(Pe)).
  double truncation = 1e-7;
  // Beyond these the series is not the tool: more modes than this per axis (a Gaussian narrower
  // than about L / 500), or Pe above kMaxPeclet (rounding, 1e-16, amplified by exp(Pe) > 5e-8).
  static constexpr int kMaxModes = 1024;
  static constexpr double kMaxPeclet = 20.0;
  double Peclet() const;
  // Modes along x and y for the truncation above.
  int ModesX() const;
  int ModesY() const;
  // Whether the series solves this problem, and if not why (D = 0, a decaying ambient, too many
  // modes, too strong an advection).
  bool Applies(std::string* why) const;
};

class ExactField : public FieldSource {
 public:
  explicit ExactField(const ExactFieldOptions& o);
  FieldSample Sample(double x, double y, double t) override;
  double ambient() const override { return o_.ambient; }
  // The whole grid at once: two matrix products per frame.
  void SampleGrid(const GridGeometry& g, double t, std::vector<double>* out) override;
  int modes_x() const { return mx_; }
  int modes_y() const { return my_; }

 private:
  // Modal amplitudes C (mx x my) of w at time t (cached for the last t asked).
  const Eigen::MatrixXd& Modes(double t);

  ExactFieldOptions o_;
  int mx_ = 0, my_ = 0;
  double ax_ = 0, ay_ = 0, k_ = 0, xc_ = 0, yc_ = 0;
  Eigen::VectorXd kx_, ky_;                // m pi / L
  Eigen::MatrixXd release_x_, release_y_;  // per release (columns): amplitude-free sine coefficients
  Eigen::MatrixXd source_x_, source_y_;    // per source
  Eigen::MatrixXd mu_;                     // mu_mn + k
  double cached_t_ = -1.0;
  Eigen::MatrixXd c_;
  // The grid last asked for and its sines (a scoring grid is asked every step).
  GridGeometry grid_{};
  Eigen::MatrixXd grid_sx_, grid_sy_;  // (nx x mx), (my x ny)
  Eigen::VectorXd grid_ex_, grid_ey_;  // exp(a (r - rc)) per node
};

}  // namespace coplan
