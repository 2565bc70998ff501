// Parametric release estimator (estimator.kind = source): the field is one instantaneous
// Gaussian release at t = 0 of unknown amplitude A, position (x0, y0) and width s, carried by
// the PDE with unknown theta, in the rectangular domain with walls held at ambient. It fits all
// the readings seen so far by nonlinear least squares on the exact solution, so the readings'
// information about D and v reaches theta undiluted by a grid or a filter; it assumes the
// release's shape, and says so when the readings disagree (the fit check below).
//
// The exact solution of  c_t = D lap c - v . grad c + k c  (c = excess over ambient, k = theta of
// term z, theta of z_x, z_y = -v), c = 0 on the walls, c(., 0) = A exp(-|r - r0|^2 / (2 s^2)):
//   c = exp(k t) exp(a . (r - rc) - b t) w,  a = v / (2 D),  b = |v|^2 / (4 D)   (rc: domain centre)
// where w solves the heat equation w_t = D lap w with w = 0 on the walls, so it separates:
//   w = A sum_n Bx_n e^{-D (n pi / Lx)^2 t} sin(n pi (x - X0) / Lx)  times the same in y,
//   Bx_n = 2 / Lx  int_X0^X0+Lx  exp(-(x - x0)^2 / (2 s^2) - a_x (x - xc)) sin(n pi (x - X0) / Lx) dx
// (Simpson quadrature; the release is cut at the walls as the simulated truth cuts it).
//
// Fit: parameters u = [log A, x0, y0, log s, then per term: log D (lap), theta (z_x, z_y, z)],
// residuals (y_i - ambient - c(r_i, t_i; u)) / sigma_i over every reading so far, plus weak priors
// on the width and theta (pseudo-readings: an early fit is ill-posed without them); Levenberg-
// Marquardt with a forward-difference Jacobian, warm-started every step (iterations_per_step),
// and a fresh multi-start (a grid of release positions, A by linear least squares, the best few
// polished, over a long record one LM iteration per step) each time the number of readings
// doubles, kept only when it fits better. theta's
// covariance: the Gauss-Newton (J'J)^-1 scaled by max(1, chi^2 per degree of freedom).
//
// Fit check: chi^2 per reading above misfit_chi2 (after min_readings) means the readings do not
// look like one Gaussian release carried by this PDE; such steps are counted (Status) and the
// shells warn. The std map is the delta-method std of c from u's covariance.
#pragma once
#include <deque>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coplan/grid.hpp"
#include "coplan/reading_estimator.hpp"
#include "coplan/spline.hpp"
#include "coplan/terms.hpp"

namespace coplan {

// What the model's one source is: a release at t = 0 (a puff), or a continuous source of constant
// rate from an unknown start t0 on (a leak): parameters [log q, xs, ys, log sigma, t0], each mode
//   w_mn(t) = q Bx_m By_n (1 - exp(-kap_mn (t - t0))) / kap_mn  for t > t0 (0 before),
//   kap_mn = D ((m pi / Lx)^2 + (n pi / Ly)^2) + |v|^2 / 4D - k
// (exp(-kap_mn tau) is the product of one exponential per axis: one pass of exps per axis and
// step, not per mode), c = exp(a . (r - rc)) sum_mn w_mn X_m Y_n: a double sum per reading.
// A switching leak: the same on [t0, t1) and again from t2 on (t0 <= t1 <= t2: it stops and starts
// once), parameters [log q, xs, ys, log sigma, t0, t1, t2].
enum class SourceShape { kPuff, kLeak, kSwitchingLeak };

struct SourceOptions {
  SourceShape shape = SourceShape::kPuff;
  GridGeometry domain;                     // walls on its edges (the map grid spans the domain)
  double ts_s = 1.0;                       // s
  double ambient = 0.0;                    // units: walls and the excess's zero
  std::vector<Term> terms = {Term::kLap};  // lap needed; z_x, z_y, z optional
  int modes = 64;                          // sine modes per axis
  int quadrature = 512;                    // Simpson intervals per axis for the coefficients (even)
  double d_initial_m2_s = 0.004;           // first guess of D, and the prior median before a fit
  double sigma_initial_m = 0.3;            // first guess of the release width
  int min_readings = 100;                  // readings before the first fit (fewer: the release's position is a guess)
  int starts_per_axis = 7;                 // multi-start grid of release positions per axis
  int starts_polished = 3;                 // best starts polished by LM
  int iterations_per_step = 1;             // warm LM iterations per step (>= 1: the covariance needs J)
  int iterations_restart = 12;             // LM iterations of each polished start
  // A restart over at most this many readings runs at once; over more, its starts are polished
  // polish_per_step iterations per step, one after the other, each kept only if it then fits the
  // step's readings better than the warm fit: a real-time mapper at 20 steps/s has 50 ms a step,
  // and a whole restart over 1600 readings took about 150 ms here: realtime default.json lost 44-52
  // waypoints a run with every restart at once, 36-52 with 3 iterations per step, 0-4 with these.
  int restart_at_once_readings = 200;
  int polish_per_step = 1;
  // Readings kept at most: beyond, every other one of the older half is dropped (SourceEstimator
  // Thin): a fit's cost per step and its memory stay bounded on a long mission. 4000 is 1000 steps
  // of 4 agents (a 575-step mission keeps all of its 2300).
  int max_readings = 4000;
  double misfit_chi2 = 2.0;  // chi^2 per reading above this: the release does not fit
  // Weak priors (source_model.cpp says why): sd of log amplitude (about e x the largest excess
  // read), of log width, of log D, of each v component (m/s), of the decay rate (1/s). None on
  // the position.
  double amplitude_log_prior_std = 1.5;
  double sigma_log_prior_std = 1.0;
  double d_log_prior_std = 1.0;
  double v_prior_std_m_s = 0.005;
  double decay_prior_std_1_s = 0.001;
  bool nonnegative = true;  // clip the output map at ambient
  bool IsValid(std::string* error) const;
};

class SourceEstimator : public ReadingEstimator {
 public:
  struct Status {
    long long assimilated = 0;
    long long rejected_outside = 0;
    long long rejected_nonfinite = 0;
    long long fits = 0;           // steps with a fit
    long long restarts = 0;       // multi-starts run
    long long restarts_kept = 0;  // multi-starts that beat the warm fit
    long long misfit_steps = 0;   // fitted steps whose chi^2 per reading > misfit_chi2
    double chi2_per_reading = 0;  // of the last fit (NaN before the first)
    // Mean squared normalised error of the last kPredictiveWindow readings as the fit before each
    // predicted it (out of sample: what a wrong shape cannot hide by fitting; NaN before a fit).
    double predictive_chi2 = std::numeric_limits<double>::quiet_NaN();
    long long predicted = 0;  // readings predicted so far
    long long thinned = 0;    // readings dropped to keep at most max_readings
    bool fitted = false;
  };

  explicit SourceEstimator(const SourceOptions& o);
  // Stores the step's readings (time = steps so far x ts) and refits: Store, then Fit.
  void Analyse(const std::vector<RawReading>& readings) override;
  // The two halves: the readings kept (and predicted by the fit so far), and a refit (when there
  // were new readings; a fit left for steps catches up by its restarts).
  void Store(const std::vector<RawReading>& readings);
  void Fit(bool new_readings);
  size_t stored() const { return readings_.size(); }
  static constexpr int kPredictiveWindow = 100;
  // Advances the estimator's clock by ts (the model is evaluated at the new time).
  void Forecast() override;
  FieldSample Probe(double x, double y) const override;
  void MapOn(const GridGeometry& g, std::vector<double>* mean, std::vector<double>* stdev) const override;
  ThetaVec theta() const override;
  ThetaMat theta_covariance() const override;
  std::unique_ptr<ReadingEstimator> Clone() const override { return std::make_unique<SourceEstimator>(*this); }
  bool CopyFrom(const ReadingEstimator& o) override {
    const auto* e = dynamic_cast<const SourceEstimator*>(&o);
    if (e) *this = *e;
    return e != nullptr;
  }
  const Status& status() const { return status_; }
  double time_s() const { return step_ * o_.ts_s; }  // the model's time (steps forecast x ts)
  // Empty when the fit is fine; else what a user must know: the readings did not look like one
  // Gaussian release carried by this PDE on so many steps (chi^2 per reading), so theta is not to
  // be trusted.
  std::string FitWarning() const;
  // The release parameters fitted: amplitude (a leak's rate), x0, y0, sigma (physical units).
  Eigen::Vector4d release() const;
  // A leak's start t0 and the std of the fit's release parameters (amplitude or rate, x0, y0,
  // sigma, t0, t1, t2; 0 where the shape has none), from the covariance of u.
  double leak_start() const { return leaky() ? u_(4) : 0.0; }
  // A switching leak's stop and restart (its start for a leak: no pause).
  double leak_stop() const { return o_.shape == SourceShape::kSwitchingLeak ? u_(5) : leak_start(); }
  double leak_restart() const { return o_.shape == SourceShape::kSwitchingLeak ? u_(6) : leak_start(); }
  // How long within [a, b] the fitted source emits (0 for a puff or before a fit).
  double OnTime(double a, double b) const;
  Eigen::VectorXd release_std() const;
  // The covariance of the release's place (x0, y0), m^2 (zero before a fit).
  Eigen::Matrix2d place_covariance() const {
    return status_.fitted ? Eigen::Matrix2d(cov_u_.block<2, 2>(1, 1)) : Eigen::Matrix2d::Zero();
  }
  // Excess over ambient of the model with parameters u at (x, y, t) (tests; no clipping).
  double Excess(const Eigen::VectorXd& u, double x, double y, double t) const;
  // u of physical values: release (A or q, x0, y0, s), a leak's start t0, and theta per term.
  Eigen::VectorXd ToParameters(const Eigen::Vector4d& release, const ThetaVec& theta, double t0 = 0) const;
  // Leading release parameters of u (4 for a puff, 5 for a leak), then theta per term.
  int lead() const { return o_.shape == SourceShape::kSwitchingLeak ? 7 : o_.shape == SourceShape::kLeak ? 5 : 4; }
  bool leaky() const { return o_.shape != SourceShape::kPuff; }
  int parameters() const { return lead() + static_cast<int>(o_.terms.size()); }

 private:
  struct Shape {  // the model of one u, ready to evaluate
    bool ok = false;
    double amplitude = 0, d = 0, ax = 0, ay = 0, rate = 0;  // rate: k - b (1/s)
    Eigen::VectorXd bx, by;                                 // sine coefficients of the release per unit amplitude
    double t0 = 0, t1 = 0, t2 = 0;                          // a leak's start, stop and restart
    Eigen::MatrixXd inv_kap;                                // a leak's 1 / kap_mn
  };
  struct Stored {
    double x, y, value, inv_sigma;
    int step;
  };
  Shape Prepare(const Eigen::VectorXd& u) const;
  // Residuals of every stored reading for each u in us (one column per u): one pass over the
  // readings, each reading's sine basis computed once for all the u.
  void Residuals(const std::vector<Eigen::VectorXd>& us, Eigen::MatrixXd* r) const;
  void LeakResiduals(const std::vector<Shape>& sh, Eigen::MatrixXd* r) const;
  double Ssr(const Eigen::VectorXd& u) const;
  // One LM iteration from u (lambda kept between calls); returns the new SSR, fills J'J.
  double Iterate(Eigen::VectorXd* u, double* lambda, Eigen::MatrixXd* jtj) const;
  // A fresh multi-start; returns the SSR of the fit kept and J'J of its last Jacobian.
  double Restart(Eigen::MatrixXd* jtj);
  // The starts_polished best starts of the position grid (amplitude fitted linearly).
  std::vector<Eigen::VectorXd> RankedStarts() const;
  // Polishes the first pending start polish_per_step iterations; when it has had its
  // iterations_restart, keeps it if it beats warm_ssr (returns true) and drops it.
  bool PolishPending(double warm_ssr);
  // Reading i's sine basis along axis 0 (x) or 1 (y): cached, or computed into scratch.
  const double* Basis(size_t i, int axis, double* scratch) const;
  Eigen::VectorXd Clamp(Eigen::VectorXd u) const;
  void Thin();  // max_readings: every other reading of the older half dropped
  void GridOf(const Shape& s, const GridGeometry& g, double t, std::vector<double>* out) const;
  double Value(const Shape& s, double x, double y, double t) const;
  // A leak's modal amplitudes at t per unit rate (modes x modes): (1 - e^-kap tau) / kap.
  void LeakModes(const Shape& s, double t, Eigen::MatrixXd* g) const;
  double DiffStep(int j) const;
  // sin(n kappa (p - p0)), n = 1..modes, by the Chebyshev recurrence.
  void SineBasis(double kappa, double p, double* out) const;

  SourceOptions o_;
  double lx_ = 0, ly_ = 0, xc_ = 0, yc_ = 0;
  std::vector<Stored> readings_;
  // The first kMaxCachedReadings readings' sine bases (2 x modes doubles each: 1 KB at 64 modes),
  // fixed by their positions; later readings' are recomputed at each evaluation.
  static constexpr size_t kMaxCachedReadings = 100000;
  std::vector<double> basis_;
  size_t cached_ = 0;
  int step_ = 0;  // steps forecast so far (the model's time is step_ x ts)
  long long next_restart_ = 0;
  Eigen::VectorXd u_, initial_u_;
  Eigen::VectorXd prior_mean_, prior_inv_sd_;  // the weak priors as pseudo-readings (0: none)
  Eigen::MatrixXd cov_u_;                      // covariance of u (empty before the first fit)
  double lambda_ = 1e-3;
  double max_excess_ = 0;  // largest reading less ambient so far
  int first_seen_step_ = -1;
  std::deque<double> predictive_;  // the last readings' squared normalised prediction errors  // the step of the first
                                   // reading well above the noise (a leak's start guess)
  Shape shape_;                    // Prepare(u_)
  struct Pending {
    Eigen::VectorXd u;
    double lambda;
    int iterations;
  };
  std::vector<Pending> pending_;  // the starts of a restart under way
  Status status_;
  Eigen::MatrixXd quad_sin_x_, quad_sin_y_;  // modes x (quadrature + 1): sin at quadrature nodes
  Eigen::VectorXd quad_w_x_, quad_w_y_;      // Simpson weights (including 2 / L)
};

}  // namespace coplan
