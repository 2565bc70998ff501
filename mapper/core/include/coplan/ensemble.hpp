// Joint state-parameter ensemble estimator (estimator.kind = ensemble): an ensemble Kalman
// filter whose state is the whole field on its own grid plus the PDE coefficients theta.
// Each member is run forward through the model with its own theta, so the information about
// D and v that lies in how the plume moves and spreads over the record reaches theta through
// the ensemble's cross-covariances (state augmentation: Anderson 2001; Evensen 2009, ch. 9).
//
//   state x = [ z(node 0..n_c-1) ; u ; (q, c_x, c_y) ],  u_i = log D (term lap), u_i = theta_i
//   (other terms); the release's rate and centre only with release_rate_std > 0 (1' below)
//   (1) forecast: every member  z <- z + ts sum_i theta_i(u) phi_i(z)   (explicit sub-steps,
//       Dirichlet ambient walls; theta_i(u) clamped to the physical box for the step only)
//   (2) analysis, one raw reading y at r with noise sigma at a time (serial square-root EnKF,
//       Whitaker & Hamill 2002):
//         h_n = H x_n (Catmull-Rom bicubic at r),  hbar = mean h_n,  a_n = h_n - hbar,
//         s2 = a'a/(N-1),  d = y - hbar,
//         K_j = rho_j cov(x_j, h) / (s2 + sigma^2)      rho_j: Gaspari-Cohn (field nodes),
//                                                        1 for theta (no localisation)
//         x_jn <- x_jn + K_j (d - alpha a_n),  alpha = 1 / (1 + sqrt(sigma^2 / (s2 + sigma^2)))
//   (3) inflation by relaxation to prior spread (RTPS, Whitaker & Hamill 2012), per row:
//         A_j <- A_j (1 + r (s_b,j - s_a,j) / s_a,j): keeps the analysis mean, so theta is not
//         biased (multiplicative inflation plus clipping at zero biased D by +27..34 % in a
//         prototype); then a spread floor on each theta row (the model's own error: the
//         ensemble grid is coarser than the world).
//   (4) output: mean and per-node std; where the field is an excess over ambient the output
//       mean is clipped at ambient (members are not clipped: clipping them biases theta).
//
// Failure modes (counted in Status, never thrown): a reading outside the grid or non-finite;
// an innovation beyond gate_sigma predicted sigmas (gated); a non-finite member (replaced by
// the ensemble mean plus another member's anomaly); divergence: the running mean of the
// normalised innovation squared d^2/(s2+sigma^2) above divergence_nis (the ensemble is
// over-confident: its field anomalies are inflated back to consistency, once per episode);
// collapse: the ensemble's predicted-reading spread below collapse_ratio of the noise sigma.
#pragma once
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coplan/grid.hpp"
#include "coplan/random.hpp"
#include "coplan/reading_estimator.hpp"
#include "coplan/release_identifier.hpp"
#include "coplan/spline.hpp"
#include "coplan/terms.hpp"

namespace coplan {

// The largest members x grid nodes state an EnsembleEstimator takes (800 MB of doubles).
constexpr double kMaxEnsembleValues = 1e8;

// v folded into [lo, hi] as by mirrors at both ends: a finite v lands inside (the release centre's
// rows after an analysis moved them out of the room); a non-finite one is returned as it is, and
// with hi <= lo the answer is lo.
double ReflectInto(double v, double lo, double hi);

struct EnsembleOptions {
  GridGeometry grid = GridGeometry::Spanning(3.5, 3.5, 36, 36);  // its own field grid (the scenario's default)
  double ts_s = 1.0;                                             // s
  double ambient = 0.0;                                          // units: walls, background, and the excess's zero
  int members = 100;                                             // N
  uint64_t seed = 1;
  std::vector<Term> terms = {Term::kLap};
  // Prior of theta: lap is log-normal (median d_median, log sd d_log_std); z_x, z_y normal
  // (0, v_std) in m/s; z normal (0, decay_std) in 1/s. Only these four terms are supported.
  double d_median_m2_s = 0.004;
  double d_log_std = 1.0;
  double v_std_m_s = 0.005;
  double decay_std_1_s = 0.001;
  // Spread floors (model error the ensemble cannot see): log D, m/s, 1/s.
  double d_log_floor = 0.01;
  double v_floor_m_s = 1e-4;
  double decay_floor_1_s = 1e-5;
  // Physical box for the forecast: D in [min, max], |v| components <= max_speed, decay >= 0.
  double min_diffusivity = 1e-5;  // m^2/s
  double max_diffusivity = 0.05;  // m^2/s
  double max_speed = 0.05;        // m/s
  double safety = 0.9;            // fraction of the explicit stability limit per member
  int max_substeps = 400;         // per member and step
  // Initial field of each member: ambient plus 1..blobs_max Gaussian blobs anywhere.
  int blobs_max = 2;
  double blob_amplitude_min = 1000.0, blob_amplitude_max = 16000.0;  // units, log-uniform
  double blob_sigma_min_m = 0.15, blob_sigma_max_m = 0.5;            // uniform
  // Gaspari-Cohn support radius (weight 0 beyond), m: wide enough that the field update stays
  // coherent over the plume, else v absorbs each reading's misfit (docs/NOTES.md, defaults).
  double localisation_m = 4.0;
  double rtps_field = 0.5;  // RTPS factor of the field rows, [0, 1]
  // RTPS factor of the theta rows, [0, 1]: larger reports a larger theta std (docs/NOTES.md,
  // defaults: 0.1 makes error / std about 1 over the family).
  double rtps_theta = 0.1;
  double gate_sigma = 5.0;  // innovation gate, predicted sigmas; 0 = off
  // Bounded influence (Huber), predicted sigmas, 0 = off: a reading beyond it is assimilated with
  // its noise inflated so that its normalised innovation is huber_sigma (below gate_sigma).
  double huber_sigma = 0.0;
  bool nonnegative = true;       // the field is an excess over ambient: clip the output mean
  double divergence_nis = 4.0;   // running NIS above this = divergence
  int nis_window = 100;          // readings in the running NIS mean
  double collapse_ratio = 0.03;  // predicted-reading sd below this x noise sd = collapse
  // A run of gate refusals is evidence against the state, not against the readings: when the
  // running share of refused readings (over nis_window) exceeds gate_distrust_share, the gate is
  // distrusted (every reading is admitted) and the state's spread is widened by
  // gate_distrust_inflation (field anomalies and theta's), until the share and the running NIS of
  // every reading are back below half their limits. 0 = the gate is always trusted.
  double gate_distrust_share = 0.2;
  double gate_distrust_inflation = 2.0;
  // A continuous release at an unknown place (a leak, a burner: the recorded lab plume grows for a
  // minute before it decays), on when release_rate_std > 0: three more state rows, the rate q
  // (field units per s at the release's centre; prior half-normal of sd release_rate_std, then a
  // random walk of release_rate_walk per sqrt(s), so it can start and stop; the forecast uses it
  // clipped at >= 0) and the centre (prior uniform over the domain), which every member carries:
  //   (1') z <- z + ts max(q, 0) exp(-|r - c|^2 / (2 release_sigma^2))   after each forecast.
  // The release rows are relaxed like theta's (rtps_theta) and are not part of theta.
  double release_rate_std = 0.0;   // units/s; 0 = no release rows
  double release_rate_walk = 0.0;  // units/s per sqrt(s)
  double release_sigma_m = 0.15;   // m
  // A random walk of each advection component, m/s per sqrt(s): for a flow that changes over the
  // mission (0 = v constant, as the PDE has it).
  double v_walk_m_s = 0.0;
  double release_position_walk_m = 0.0;  // random walk of the centre, m per sqrt(s) (keeps its spread)
  // Model error of the field, relative, per sqrt(s) (0 = off): after each forecast every member's
  // excess over ambient is multiplied by exp(s xi - s^2/2), s = field_error_rel sqrt(ts), xi a
  // smooth random field of unit variance and Gaussian correlation of length field_error_length_m
  // (random Fourier features, field_error_modes cosines; Rahimi & Recht 2007). Mass the model
  // keeps where nobody reads gains spread as it ages, so the info law values going to see it and
  // a reading there moves it (the PDE alone lets the members agree on mass no reading confirms).
  double field_error_rel = 0.0;
  double field_error_length_m = 0.5;
  int field_error_modes = 16;
  // The identifier beside the members (release_identifier.hpp): its fits' domain, ts, ambient and
  // terms are the ensemble's own (Identifier()).
  IdentifierOptions identifier;
  IdentifierOptions Identifier() const;
  bool IsValid(std::string* error) const;
};

class EnsembleEstimator : public ReadingEstimator {
 public:
  using Reading = RawReading;
  struct Status {
    long long assimilated = 0;
    long long rejected_outside = 0;    // position outside the grid
    long long rejected_nonfinite = 0;  // non-finite position, value or noise
    long long rejected_gate = 0;       // innovation beyond gate_sigma
    long long downweighted = 0;        // innovation beyond huber_sigma: assimilated with its noise inflated
    long long reset_members = 0;       // non-finite members replaced
    long long divergence_events = 0;   // times the running NIS crossed divergence_nis
    long long collapsed_steps = 0;     // steps whose predicted-reading spread was below collapse
    double nis_mean = 1.0;             // running normalised innovation squared (1 when consistent)
    // The same over every judged reading, the refused ones too: what the gate's refusals hide.
    double nis_all_mean = 1.0;
    double gated_share = 0.0;       // running share of judged readings the gate refused
    long long judged = 0;           // readings that reached the gate
    long long readmitted = 0;       // readings the gate would have refused, admitted while distrusted
    long long distrust_events = 0;  // times the gate came to be distrusted
    int last_substeps_max = 0;      // largest member sub-step count in the last forecast
  };
  // The release's rate (clipped at 0 member by member, as the forecast uses it) and centre:
  // member mean and sd (release_rate_std > 0 only).
  struct Release {
    double rate = 0, rate_std = 0, x_m = 0, x_std = 0, y_m = 0, y_std = 0;
  };

  explicit EnsembleEstimator(const EnsembleOptions& o);
  // (2)-(3): assimilates the readings of one step (in order), then inflates.
  void Analyse(const std::vector<Reading>& readings) override;
  // (1): advances every member by ts.
  void Forecast() override;

  // Ensemble mean of the field and its gradient at a point (Catmull-Rom on the mean grid).
  FieldSample Probe(double x, double y) const override;
  // Where a reading would tell most (planner.law = info): the interior node maximising the
  // mutual information of a reading there with the field and with each theta term,
  //   I(r) = 1/2 log(1 + s2/R) + sum_t -1/2 log(1 - rho_t^2 s2/(s2 + R))   (nats),
  // s2 the ensemble variance at r, rho_t its correlation with theta_t, R the last reading noise
  // variance, discounted by distance from `from` as exp(-|r - from| / reach_m).
  Eigen::Vector2d InfoTarget(const Eigen::Vector2d& from, double reach_m) const;
  // Mean (clipped at ambient when nonnegative) and std of the field resampled onto g.
  void MapOn(const GridGeometry& g, std::vector<double>* mean, std::vector<double>* stdev) const override;
  // theta in physical units (D, -v_x, ...): member mean and sample covariance.
  ThetaVec theta() const override;
  ThetaMat theta_covariance() const override;
  std::unique_ptr<ReadingEstimator> Clone() const override { return std::make_unique<EnsembleEstimator>(*this); }
  bool CopyFrom(const ReadingEstimator& o) override {
    const auto* e = dynamic_cast<const EnsembleEstimator*>(&o);
    if (e) *this = *e;
    return e != nullptr;
  }
  const Status& status() const { return status_; }
  // Why the run's own evidence says the estimate is not to be trusted, in a sentence; empty when
  // it is consistent: the share of readings the gate refused (kMaxRefusedShare), the innovations
  // at the end against what the ensemble predicts (divergence_nis), a theta that has not settled
  // (kSettleSteps, kSettleSigmas), and a theta spread held at its floor while any holds (the
  // reported std then says nothing of the error).
  std::string ConsistencyProblem() const;
  static constexpr double kMaxRefusedShare = 0.02;  // at gate_sigma 5 a consistent filter refuses ~1e-6
  // A theta term that moved by more than kSettleSigmas of its final std over the last kSettleSteps
  // steps has not settled: the field's parameters may be changing (a wind that turns), which the
  // model (constant theta) cannot follow, and its std does not cover its error. Measured on draws
  // the family benchmark does not print (seeds 301..): over 200 steps the puff family moves by at
  // most 0.8 (diffusion) and 1.7 (advection) of its std; a wind that turns by 2.7-18 in 7 of 16.
  static constexpr int kSettleSteps = 200;
  static constexpr double kAgreeSigmas = 4.0;
  static constexpr double kSettleSigmas = 2.5;
  bool has_release() const { return r_ > 0; }
  // The leak's place as a probability density on g (1/m^2; empty without the identifier): the leak
  // fit's place, normal with its std, as its mass in each node's cell over the cell's area (so that
  // a place known to a millimetre still integrates to 1 over the nodes); uniform before a fit.
  void SourceDensity(const GridGeometry& g, std::vector<double>* out) const;
  // The identifier (null when off) and whether its leak fit stands in for the members' theta and map.
  const ReleaseIdentifier* identifier() const { return id_.empty() ? nullptr : &id_.front(); }
  bool leak_identified() const { return !id_.empty() && id_.front().leaky() != nullptr; }
  Release release() const;
  // Where the field peaks, over the members: each member's largest interior node, their mean and
  // std (m). Near a continuous source (downwind under advection), the puff's centre for a puff.
  struct Peak {
    double x_m = 0, x_std = 0, y_m = 0, y_std = 0;
  };
  Peak MembersPeak() const;
  const EnsembleOptions& options() const { return o_; }
  int members() const { return o_.members; }
  int cells() const { return o_.grid.size(); }
  // Row-major state: rows = cells, theta parameters (u), the release's rows; columns = members.
  using StateMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const StateMatrix& state() const { return x_; }
  // Replaces the ensemble (tests, warm starts); false if the shape does not match.
  bool SetState(const StateMatrix& x);
  // Physical theta of u for term i (D = exp(u) for lap).
  double ToTheta(int i, double u) const;

 private:
  void Assimilate(const Reading& r, double* predicted_sd);
  void FoldReleaseIntoRoom();  // the release centre's rows reflected into the interior (ReflectInto)
  // The gate and the bounded influence for a reading of innovation d, predicted variance s2 and
  // normalised innovation nis: false (counted) when refused, else *R (its noise variance) as used.
  bool Weigh(double d, double s2, double nis, double* R);
  void RepairNonFinite();
  void ApplySpreadRules(const Eigen::VectorXd& prior_sd);
  double Localisation(int cell, double x, double y) const;
  void AddRelease();     // (1') and the rate's random walk
  void AddFieldError();  // field_error_rel's multiplicative smooth noise, member by member
  // Member mean of every field node, computed once per state (Probe and MapOn share it).
  const std::vector<double>& FieldMean() const;

  // The members' theta rows drawn from the leak fit's theta and covariance (leak_identified()).
  void AdoptLeakTheta();
  // With the puff identified, two estimates of one theta: the members' and the release fit's; a
  // term on which they differ by more than kAgreeSigmas of their combined std, in a sentence.
  std::string DisagreesWithThePuffFit() const;
  // The leak fit's source over the step just forecast, added to every member (leak_identified()).
  void AddIdentifiedLeak();
  ThetaVec MembersTheta() const;
  ThetaMat MembersThetaCovariance() const;

  EnsembleOptions o_;
  std::vector<ReleaseIdentifier> id_;  // the identifier, if on (a vector: the estimator stays copyable)
  int p_ = 0;                          // theta parameters
  int r_ = 0;                          // release rows (rate, x, y) after theta's, 0 or 3
  StateMatrix x_;
  GaussianStream rng_;
  Status status_;
  bool diverged_ = false;
  bool distrust_gate_ = false;
  std::deque<std::vector<double>> trail_;  // theta after each of the last kSettleSteps + 1 analyses
  // Widens the state's spread about its mean by f: the field anomalies, and theta's rows too.
  void Inflate(double f, bool theta);
  // Adds spread where the state may have none: to each member's field one blob drawn from the
  // prior's blob distribution, less the members' mean of them (the mean is kept).
  void AddPriorSpread();
  double last_noise_std_ = 1.0;
  std::vector<double> member_, scratch_;
  std::vector<double> xi_, ca_, sa_, cb_, sb_;  // AddFieldError's field and its separable factors
  mutable std::vector<double> mean_;
  mutable bool mean_ok_ = false;                     // mean_ is that of the current state
  mutable std::vector<CatmullRomStencil> stencils_;  // MapOn's output grid, node by node
  mutable GridGeometry stencil_grid_;
  Eigen::VectorXd h_, a_;
};

// The noise sigma the ensemble assumes for a reading of a sensor with this sigma: floored at
// one field unit, so that a noise-free run stays well posed (as the cooperative filter's).
inline double ReadingNoiseStd(double sensor_noise_std) { return sensor_noise_std > 1.0 ? sensor_noise_std : 1.0; }

// Gaspari-Cohn fifth-order compactly supported correlation (Gaspari & Cohn 1999, eq. 4.10) of
// distance r for support radius s (zero for r >= s; half-width c = s/2).
double GaspariCohn(double r, double support);

}  // namespace coplan
