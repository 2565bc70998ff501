// Cooperative Kalman filter at the centre of a sensor formation
// (You & Wu, Section VI, eq. 17-21; after Zhang & Leonard, IEEE TAC 55(3) 2010).
//
// State (9, named in StateIndex): x = [z, z_x, z_y, h_xx, h_xy, h_yy, z_t, z_tx, z_ty] at
// (r_c^k, t_k): a local space-time model z(r_c + d, t_k + tau) ~ z + g.d + d'Hd/2 + tau (z_t + g_t.d).
// The paper's X(k) = [z, grad z] at (r_c^k, k) and (r_c^k, k-1) is a linear map of it
// (z(k-1) = z - ts z_t, grad z(k-1) = grad z - ts g_t, H(k-1) = H), published with its
// covariance. Differences from the paper, and why:
//  - the Hessian is a state (the paper feeds an external H-hat into eq. 21), so lap z comes
//    with a covariance;
//  - the time derivative is a state with a random-walk model instead of the identified model
//    (the paper's U(k)): z-hat(k) - z-hat(k-1) is then a smoothed, data-driven estimate that
//    does not feed theta-hat back into the regression that estimates it.
// Prediction from k to k+1 with Delta = r_c^{k+1} - r_c^k (eq. 17-20):
//   (1) z   += Delta.g + Delta'H Delta/2 + ts (z_t + g_t.Delta)     g += H Delta + ts g_t
//       z_t += g_t.Delta                                              H, g_t unchanged
//   (2) P = F P F' + Q   (random walks on H, z_t, g_t; truncation noise on z, g)
// Update with the N readings of step k (eq. 21), one scalar at a time:
//   (3) h = [1, d_x, d_y, d_x^2/2, d_x d_y, d_y^2/2, 0, 0, 0], d = r_i^k - r_c^k
//   (3') R = sigma^2 + s_i^2 |grad z at d|^2 for a position reported with a std s_i (robots)
//   (4) s = h P h' + R;  Mahalanobis gate nu^2/s <= gate^2 against the prior, else the reading
//       is left out (unless most readings fail: then the prior is wrong and all are used)
//   (5) K = P h' / s;  x += K nu;  P = (I - K h) P (I - K h)' + K R K'  (Joseph form)
// Fixed-lag smoothing for identification (Rauch-Tung-Striebel over the last L steps):
//   (6) C_j = P_j F_{j+1}' (P^-_{j+1})^-1,  x^s_j = x_j + C_j (x^s_{j+1} - x^-_{j+1}),
//       P^s_j = P_j + C_j (P^s_{j+1} - P^-_{j+1}) C_j'
// The identifier regresses on the smoothed pair (j-1, j), j = k - L, with the lag-one smoothed
// cross-covariance C_{j-1} P^s_j: z-hat(r_c^j, j) - z-hat(r_c^j, j-1) is then the smoothed
// difference of the two steps' own estimates (not the model's derivative state), two-sided,
// with no filter lag.
#pragma once
#include <algorithm>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "coplan/center_estimate.hpp"
#include "coplan/fixed_lag_smoother.hpp"
#include "coplan/terms.hpp"

namespace coplan {

// The cooperative filter's state slices (x and P of CooperativeKf): the value, the gradient,
// the Hessian's three entries, the time derivative and its gradient at the formation centre.
namespace kf_state {
enum Index : int { kZ = 0, kZx, kZy, kHxx, kHxy, kHyy, kZt, kZtx, kZty, kCount };
constexpr int kSpatial = kZt;  // z, gradient, Hessian: the local quadratic (its first six)
}  // namespace kf_state

struct CooperativeKfOptions {
  double ts_s = 1.0;               // sampling interval, s
  double sensor_noise_std = 20.0;  // reading noise sigma, field units
  // Process noise per step (standard deviations).
  double q_z = 0.1;          // model error on z, units (the schema's fusion.q_z)
  double q_grad = 5.0;       // units/m
  double q_grad_rel = 0.02;  // relative to |grad z-hat|
  double q_hess = 50.0;      // units/m^2
  double q_hess_rel = 0.05;  // relative to |H-hat|
  double q_zt = 0.05;        // random walk of dz/dt, units/s per step
  double q_zt_rel = 0.05;    // relative to |z_t-hat|
  double q_gt = 0.5;         // random walk of d(grad z)/dt, units/m/s per step
  // Initial standard deviations.
  double init_std_z = 200.0, init_std_grad = 2000.0, init_std_hess = 2e4;
  double init_std_zt = 50.0, init_std_gt = 200.0;
  double gate_sigma = 5.0;  // Mahalanobis gate on each innovation (sigmas); <= 0 disables
  int smoother_lag = 10;    // L, steps of fixed-lag smoothing for the identifier (0 = off)
  // Not the filter's own: FormationFusion's ShapeFilter (formation_shape.hpp), the random walk
  // of an agent's offset per step when its position comes with a std (0 = off).
  double shape_q_m = 0.001;
  bool IsValid(std::string* error) const;
};

// Checks a formation's slot offsets (m, relative to its centroid): N >= 3, and z, grad z and
// lap z estimable from one snapshot of readings. Returns false with the reason.
bool ValidateFormation(const std::vector<Eigen::Vector2d>& offsets, std::string* error);
// Whether z (and, with need_lap, also lap z) is estimable from one snapshot of readings with
// information omega = sum h h' (h: Taylor rows about the centre). z is not for agents all on
// one circle about the centre (sum z_i = N z_c + (N a^2/4) lap z: z only together with lap z),
// nor without readings.
bool SnapshotEstimable(const Eigen::Matrix<double, 6, 6>& omega, bool need_lap);
// Whether one snapshot (omega as above) separates z from lap z to within the formation a real
// team holds: SnapshotEstimable, or the readings' squared distances from the centre r_i^2 differ
// enough (their coefficient of variation squared >= kConcyclicCv2). SnapshotEstimable is exact:
// robots that hold a centre + triangle to a centimetre make z inestimable from one snapshot of
// four readings (a quadratic has six coefficients; only the exact symmetry made the centre's
// row e_z), yet z is then confounded with lap z only if the agents are on one circle, and the
// filter's prior carries the rest. Scale-free (omega's entries are sums over the readings:
// N = omega_00, sum r^2 = omega_11 + omega_22, sum r^4 / 4 = omega_33 + omega_55 + 2 omega_35).
bool SnapshotSeparatesZ(const Eigen::Matrix<double, 6, 6>& omega);
// Centre + triangle: 1/3; centre + two of a ring: 1/2; a ring of three with 2 cm of position
// error at 0.3 m: about 0.02 (the lost-centre case identification must be withheld for).
constexpr double kConcyclicCv2 = 0.05;

// A reading's verdict against the prior (the Mahalanobis gate, (4)).
enum class GateOutcome {
  kPass,      // within the gate, or the gate is off (gate_sigma <= 0, or the filter's first step)
  kFail,      // outside: an outlier, unless the gate is overridden (GateOverridden)
  kUnusable,  // non-finite reading or position: never used
};
// The gate override, the one rule of the central and the consensus filter: when more than half
// of a step's usable readings fail the gate, the prior is what is wrong (model mismatch, e.g. a
// fresh plume), not the readings, and every usable reading is used. Counts or, in consensus,
// their averages over the formation (the rule is scale-free).
inline bool GateOverridden(double failed, double usable) { return failed > 0 && 2 * failed > usable; }

struct KfStatus {
  long long accepted = 0;
  long long rejected_nonfinite = 0;
  long long rejected_gate = 0;
  long long gate_overridden = 0;       // steps where most readings failed the gate (prior wrong, not outliers)
  long long resets = 0;                // numerical faults that forced a re-initialisation
  long long unidentifiable_steps = 0;  // steps with identifiable() false (identification withheld)
};

class CooperativeKf {
 public:
  static constexpr int kStates = kf_state::kCount;
  using VecX = Eigen::Matrix<double, kStates, 1>;
  using MatX = Eigen::Matrix<double, kStates, kStates>;

  // Throws std::invalid_argument when o is not valid (CooperativeKfOptions::IsValid).
  explicit CooperativeKf(const CooperativeKfOptions& o);
  // One step: positions r_i^k (m) and readings p_i (units). Non-finite readings/positions are
  // skipped and counted. position_std: each position's reported 1-sigma per axis (a robot's
  // pose), m; empty or 0: exact (ReadingVariance). Never throws.
  void Step(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& readings,
            const std::vector<double>& position_std = {});
  const CenterEstimate& estimate() const { return est_; }
  // Smoothed pair of steps (j-1, j), j = steps() - L, as a CenterEstimate at r_c^j; valid when
  // smoothed_valid(). With L = 0, step j is filtered and j-1 smoothed by one step.
  const CenterEstimate& smoothed() const { return smoothed_; }
  bool smoothed_valid() const { return smoothed_valid_; }
  // Filter steps taken since initialisation (0 at the first step).
  int steps() const { return steps_; }
  const KfStatus& status() const { return status_; }
  // False once the readings of every step of the smoother window (L + 2 steps) left z
  // inestimable, i.e. confounded with lap z: the live agents are persistently on one circle
  // about the centre (e.g. the centre agent of centre + triangle lost). The filter goes on; the
  // identifier must not take rows (its D-hat is biased: docs/NOTES.md, defaults). Not for lap z
  // merely inestimable from a snapshot (centre + two, after a ring agent is lost): the filter
  // resolves that over the formation's motion. A single step with a reading
  // missing does not count: the filter carries the state across it, nor does a gated reading.
  bool identifiable() const { return unseparated_run_ < smoother_.window(); }
  // Filter state covariance (9x9, symmetric positive definite).
  const MatX& covariance() const { return P_; }
  bool initialized() const { return initialized_; }

  // One agent's share of a distributed (consensus) step (consensus_fusion.hpp): the filter's
  // only entry besides Step. Its construction begins the step (initialise at (center, z0) on the
  // first step, else predict to center); Gate judges a reading against that prior; AddGeometry
  // adds the formation's average sum h h' (for identifiable(); scale-free); Apply, once, ends
  // the step with the fused information: x = mean (the consensus on prior means), then
  //   x += P+ (q - Omega x),  P+ = (P^-1 + Omega)^-1 = P - P (I + Omega P)^-1 Omega P
  // (no inverse of P), then the numerical checks and publication (estimate(), smoother) as Step.
  class InformationStep {
   public:
    InformationStep(CooperativeKf* kf, const Eigen::Vector2d& center, double z0);
    GateOutcome Gate(const Eigen::Vector2d& position, double reading) const;
    void AddGeometry(const Eigen::Matrix<double, 6, 6>& omega) { kf_->snapshot_info_ += omega; }
    void Apply(const VecX& mean, const MatX& omega, const VecX& q, int readings_used);

   private:
    CooperativeKf* kf_;
  };
  // The observation row of a reading at offset d from the centre ((3)).
  static Eigen::Matrix<double, 1, kStates> ObservationRow(const Eigen::Vector2d& d);
  double noise_variance() const { return o_.sensor_noise_std * o_.sensor_noise_std; }
  const CooperativeKfOptions& options() const { return o_; }
  const VecX& mean() const { return x_; }
  const Eigen::Vector2d& center() const { return center_; }

 private:
  void Initialize(const Eigen::Vector2d& center, double z0);
  void Predict(const Eigen::Vector2d& new_center);
  void Begin(const Eigen::Vector2d& center, double z0);  // initialise, or predict to center
  // The snapshot geometry of this step (for identifiable()): every finite reading at offset d,
  // used or gated out (the rule is about which agents report, not about outliers).
  void AddSnapshotGeometry(const Eigen::Vector2d& d);
  // The variance of a reading at offset d whose position has a std of position_std per axis:
  // the sensor's, plus the position error through the prior's gradient there ((3')).
  double ReadingVariance(const Eigen::Vector2d& d, double position_std) const;
  GateOutcome Judge(const Eigen::Vector2d& d, double reading, double variance) const;
  void UpdateScalar(const Eigen::Vector2d& d, double reading, double variance);
  void Publish(const Eigen::Vector2d& center);
  CenterEstimate MakeEstimate(const Eigen::Vector2d& center, const VecX& x, const MatX& P, int step,
                              double shift_m) const;

  CooperativeKfOptions o_;
  bool initialized_ = false;
  int steps_ = 0;
  VecX x_ = VecX::Zero();
  MatX P_ = MatX::Zero();
  Eigen::Vector2d center_ = Eigen::Vector2d::Zero();
  double last_shift_m_ = 0;
  CenterEstimate est_;
  CenterEstimate smoothed_;
  bool smoothed_valid_ = false;
  FixedLagSmoother smoother_;
  KfStatus status_;
  Eigen::Matrix<double, 6, 6> snapshot_info_ = Eigen::Matrix<double, 6, 6>::Zero();  // this step's sum h h'
  int unseparated_run_ = 0;        // consecutive steps whose readings left z confounded with lap z
  std::vector<GateOutcome> gate_;  // per reading of this step (capacity reused)
  std::vector<double> variance_;   // per reading of this step: its variance (ReadingVariance)
};

}  // namespace coplan
