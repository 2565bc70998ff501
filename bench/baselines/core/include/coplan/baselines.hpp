// Baseline field estimators a user might pick instead of coplan (pure: Eigen + std):
//  - StaticTps: thin-plate-spline interpolation of a fixed sensor grid, no model;
//  - GridKalmanFilter: a centralised Kalman filter over the whole grid with the true PDE (the
//    accuracy oracle: it knows the model coplan has to identify);
//  - SpaceTimeGp: Gaussian-process regression of every measurement so far.
// Each produces a map on a GridGeometry, scored like coplan's (mapper_core.hpp ScoreGrid).
#pragma once
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SparseCore>

#include "coplan/grid.hpp"

namespace coplan::baselines {

// Thin-plate spline phi(r) = r^2 log r with a linear polynomial (Duchon), fitted to readings at
// fixed positions with a ridge `smoothing` on the kernel diagonal (0 = interpolate). The
// positions do not change: the saddle-point system is factored once.
class StaticTps {
 public:
  StaticTps(std::vector<Eigen::Vector2d> positions, double smoothing);
  void Fit(const std::vector<double>& values);  // one value per position
  double Evaluate(const Eigen::Vector2d& r) const;
  void EvaluateGrid(const GridGeometry& g, std::vector<double>* out) const;
  const std::vector<Eigen::Vector2d>& positions() const { return p_; }

 private:
  std::vector<Eigen::Vector2d> p_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  Eigen::VectorXd coef_;  // N kernel weights, then a0, ax, ay
};

struct GridKfOptions {
  GridGeometry grid;           // nodes spanning the domain; the boundary is Dirichlet
  double ambient = 0;          // boundary value and prior mean
  double diffusivity = 0.004;  // true D, m^2/s
  double vx = 0, vy = 0;       // true drift, m/s
  double decay = 0;            // true lambda, 1/s
  double ts_s = 1.0;
  double noise_std = 20;         // sensor noise, units
  double prior_std = 2000;       // prior std of the excess, units
  double prior_length_m = 0.25;  // prior correlation length (squared exponential), m
  double process_std = 1.0;      // per-step model error at each node, units
  bool IsValid(std::string* error) const;
};

// State: the excess over ambient at the interior nodes. Prediction: explicit sub-steps of
// dz/dt = D lap z - v.grad z - lambda z (central differences), the transition assembled once as
// a sparse matrix; update: sequential scalar updates with bilinear observation rows (Joseph
// form is not needed for a scalar update with the exact gain; P is re-symmetrised).
class GridKalmanFilter {
 public:
  explicit GridKalmanFilter(const GridKfOptions& o);
  void Step(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& readings);
  void Map(std::vector<double>* out) const;  // values at every node of o.grid (row-major)
  int substeps() const { return substeps_; }
  int states() const { return static_cast<int>(x_.size()); }

 private:
  void Update(const Eigen::Vector2d& r, double z);
  GridKfOptions o_;
  Eigen::SparseMatrix<double> A_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_, tmp_;
  int substeps_ = 1;
  bool first_ = true;
};

struct GpOptions {
  double length_space_m = 0.15;  // squared-exponential length in space (the start when fitted)
  double length_time_s = 30.0;   // and in time
  double signal_std = 1000.0;    // prior std of the excess, units
  double noise_std = 20.0;       // sensor noise, units
  double ambient = 0;            // prior mean
  int capacity = 4096;           // largest number of measurements kept (all of a run)
  // What a user of GP mapping tools would pick: the hyperparameters fitted by maximising the
  // log marginal likelihood of the last fit_window measurements (a grid over the two lengths and
  // the signal std: this kernel's likelihood is multi-modal in the lengths; the time length is
  // what lets the map follow a decaying plume), the map clipped at ambient (nonnegative). No
  // output warp: log and square-root warps mapped worse (docs/NOTES.md, defaults).
  bool fit_hyperparameters = false;
  int fit_window = 400;
  bool nonnegative = false;
  bool IsValid(std::string* error) const;
};

// Exact GP regression with an incremental Cholesky factor: Add is O(n^2), Predict O(n).
class SpaceTimeGp {
 public:
  explicit SpaceTimeGp(const GpOptions& o);
  // Adds a measurement; false (ignored) once capacity is reached or for a non-finite one.
  bool Add(const Eigen::Vector2d& r, double t, double z);
  void Solve();  // alpha = K^-1 (z - ambient), after a batch of Add
  // Fits the hyperparameters to the last fit_window measurements (fit_hyperparameters) and
  // refactors every measurement with them; returns the log marginal likelihood reached.
  double FitHyperparameters();
  double LogMarginalLikelihood(int first, double length_space_m, double length_time_s, double signal_std) const;
  const GpOptions& options() const { return o_; }
  double Predict(const Eigen::Vector2d& r, double t) const;
  void PredictGrid(const GridGeometry& g, double t, std::vector<double>* out) const;
  int size() const { return n_; }

 private:
  double Kernel(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  double Kernel(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double ls, double lt, double sf) const;
  void Refactor();
  GpOptions o_;
  std::vector<Eigen::Vector3d> x_;  // (x, y, t)
  Eigen::VectorXd y_, alpha_;
  Eigen::MatrixXd L_;  // lower Cholesky factor, top-left n x n used
  int n_ = 0;
};

// Bilinear resampling of a map on `from` onto the nodes of `to` (clamped at the edges).
void ResampleBilinear(const GridGeometry& from, const std::vector<double>& values, const GridGeometry& to,
                      std::vector<double>* out);

}  // namespace coplan::baselines
