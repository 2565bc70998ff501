#include "coplan/cooperative_kf.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "coplan/invalid.hpp"
#include "coplan/local_quadratic.hpp"

namespace coplan {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

LocalState ToLocal(const Vec6& q) {
  LocalState s;
  s.z = q(0);
  s.zx = q(1);
  s.zy = q(2);
  s.lap = q(3) + q(5);
  return s;
}

// Relative size below which an eigenvalue of the scaled snapshot information counts as zero:
// rank deficiency from geometry is exact, so round-off (~1e-16) is far below it, and a real
// formation (offsets at least a hundredth of their RMS apart) far above.
constexpr double kNullEigenvalue = 1e-9;

}  // namespace

bool CooperativeKfOptions::IsValid(std::string* error) const {
  if (!(ts_s > 0)) return Invalid(error, "ts must be > 0");
  if (!(sensor_noise_std > 0))
    return Invalid(error, "sensor noise std must be > 0 (use a small value for noise-free data)");
  if (!(q_z >= 0 && q_grad >= 0 && q_hess >= 0 && q_grad_rel >= 0 && q_hess_rel >= 0 && q_zt >= 0 && q_zt_rel >= 0 &&
        q_gt >= 0))
    return Invalid(error, "process noise values must be >= 0");
  if (!(shape_q_m >= 0 && std::isfinite(shape_q_m))) return Invalid(error, "shape_q_m must be finite and >= 0");
  if (!(init_std_z > 0 && init_std_grad > 0 && init_std_hess > 0 && init_std_zt > 0 && init_std_gt > 0))
    return Invalid(error, "initial std values must be > 0");
  return true;
}

CooperativeKf::CooperativeKf(const CooperativeKfOptions& o) : o_(o), smoother_(o.smoother_lag) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("cooperative KF: " + why);
}

bool SnapshotEstimable(const Eigen::Matrix<double, 6, 6>& omega, bool need_lap) {
  // A linear functional c'q is estimable from one snapshot iff c lies in the row space of the
  // snapshot's rows, i.e. in the range of omega = sum h h': iff c has no component along the
  // null space of omega. The Taylor rows mix units (1, m, m^2), so omega is first scaled by the
  // RMS offset rho (rows h D, D = diag(1, 1/rho, 1/rho, 1/rho^2, ...)); c = e_z and c = e_xx + e_yy
  // keep their directions under that scaling.
  if (!(omega(0, 0) > 0)) return false;
  const double rho2 = (omega(1, 1) + omega(2, 2)) / omega(0, 0);
  if (!(rho2 > 0)) return false;
  Vec6 d;
  d << 1.0, 1.0 / std::sqrt(rho2), 1.0 / std::sqrt(rho2), 1.0 / rho2, 1.0 / rho2, 1.0 / rho2;
  const Mat6 scaled = d.asDiagonal() * omega * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(scaled);
  const double top = eig.eigenvalues().maxCoeff();
  Vec6 cz = Vec6::Zero(), clap = Vec6::Zero();
  cz(0) = 1;
  clap(3) = clap(5) = 1 / std::sqrt(2.0);
  for (int i = 0; i < 6; ++i) {
    if (eig.eigenvalues()(i) > kNullEigenvalue * top) continue;
    const Vec6 v = eig.eigenvectors().col(i);
    if (std::abs(v.dot(cz)) > std::sqrt(kNullEigenvalue)) return false;
    if (need_lap && std::abs(v.dot(clap)) > std::sqrt(kNullEigenvalue)) return false;
  }
  return true;
}

bool SnapshotSeparatesZ(const Eigen::Matrix<double, 6, 6>& omega) {
  if (SnapshotEstimable(omega, false)) return true;
  const double n = omega(0, 0), r2 = omega(1, 1) + omega(2, 2), r4 = 4 * (omega(3, 3) + omega(5, 5) + 2 * omega(3, 5));
  if (!(n > 0) || !(r2 > 0)) return false;
  const double mean_r2 = r2 / n, var_r2 = r4 / n - mean_r2 * mean_r2;
  return var_r2 >= kConcyclicCv2 * mean_r2 * mean_r2;
}

bool ValidateFormation(const std::vector<Eigen::Vector2d>& offsets, std::string* error) {
  const int n = static_cast<int>(offsets.size());
  if (n < 3) return Invalid(error, "a formation needs at least 3 agents, got " + std::to_string(n));
  Mat6 omega = Mat6::Zero();
  for (const auto& o : offsets) omega += TaylorRow(o).transpose() * TaylorRow(o);
  // The gradient needs offsets spanning the plane; with fewer than 6 agents it is separated from
  // the Hessian only over several steps (the filter carries it), so only the span is checked.
  Eigen::MatrixXd D(n, 2);
  for (int i = 0; i < n; ++i) D.row(i) = offsets[i].transpose();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(D);
  if (svd.singularValues()(1) <= 1e-9 * std::max(1.0, svd.singularValues()(0)))
    return Invalid(error,
                   "formation is degenerate: offsets are collinear or coincident, the gradient is not observable");
  if (!SnapshotEstimable(omega, true)) {
    std::ostringstream os;
    os << "formation makes z and lap z indistinguishable (e.g. all agents on one circle about the centre): "
          "sum z_i = N z_c + (N a^2/4) lap z; put one agent at the centre (without one, z is estimable only from six "
          "or more agents off any one conic)";
    return Invalid(error, os.str());
  }
  return true;
}

LocalState CenterEstimate::Now() const { return ToLocal(q_now); }
LocalState CenterEstimate::Prev() const { return ToLocal(q_prev); }

void CooperativeKf::Initialize(const Eigen::Vector2d& center, double z0) {
  x_.setZero();
  x_(kf_state::kZ) = z0;
  P_.setZero();
  const double sz = o_.init_std_z, sg = o_.init_std_grad, sh = o_.init_std_hess;
  const double szt = o_.init_std_zt, sgt = o_.init_std_gt;
  P_.diagonal() << sz * sz, sg * sg, sg * sg, sh * sh, sh * sh, sh * sh, szt * szt, sgt * sgt, sgt * sgt;
  center_ = center;
  initialized_ = true;
  steps_ = 0;
  smoother_.Reset();
  smoothed_valid_ = false;
  last_shift_m_ = 0;
}

void CooperativeKf::Predict(const Eigen::Vector2d& new_center) {
  const Eigen::Vector2d D = new_center - center_;
  last_shift_m_ = D.norm();
  const double ts = o_.ts_s;
  // (1) F: space shift by Delta and time shift by ts of the local space-time model.
  MatX F = MatX::Identity();
  using namespace kf_state;
  F.topLeftCorner<kSpatial, kSpatial>() = QuadraticShift(D);
  F(kZ, kZt) = ts;
  F(kZ, kZtx) = ts * D.x();
  F(kZ, kZty) = ts * D.y();
  F(kZx, kZtx) = ts;
  F(kZy, kZty) = ts;
  F(kZt, kZtx) = D.x();
  F(kZt, kZty) = D.y();
  x_ = F * x_;
  // (2) process noise, partly relative to the current estimates (the field spans decades).
  const double gnorm = std::hypot(x_(kZx), x_(kZy));
  const double hnorm = std::sqrt(x_(kHxx) * x_(kHxx) + 2 * x_(kHxy) * x_(kHxy) + x_(kHyy) * x_(kHyy));
  const double sg = o_.q_grad + o_.q_grad_rel * gnorm;
  const double sh = o_.q_hess + o_.q_hess_rel * hnorm;
  const double szt = o_.q_zt + o_.q_zt_rel * std::abs(x_(kZt));
  MatX Q = MatX::Zero();
  Q.diagonal() << o_.q_z * o_.q_z, sg * sg, sg * sg, sh * sh, sh * sh, sh * sh, szt * szt, o_.q_gt * o_.q_gt,
      o_.q_gt * o_.q_gt;
  P_ = F * P_ * F.transpose() + Q;
  P_ = 0.5 * (P_ + P_.transpose());
  center_ = new_center;
  // The previous step's record gets the prediction it made into this one (for the smoother).
  smoother_.Predicted(steps_, F, x_, P_);
}

double CooperativeKf::ReadingVariance(const Eigen::Vector2d& d, double position_std) const {
  const double r = noise_variance();
  if (!(position_std > 0) || !d.allFinite()) return r;
  // (3') a reading taken at p_i and reported at p_i + n_i, n_i ~ N(0, s^2 I) per axis: to first
  // order c(p_i) = c(p_i + n_i) - grad c . n_i, so the position error adds s^2 |grad c|^2 to the
  // reading's variance, the gradient that of the prior's quadratic at the reading's offset.
  using namespace kf_state;
  const Eigen::Vector2d g(x_(kZx) + x_(kHxx) * d.x() + x_(kHxy) * d.y(), x_(kZy) + x_(kHxy) * d.x() + x_(kHyy) * d.y());
  const double extra = position_std * position_std * g.squaredNorm();
  return std::isfinite(extra) ? r + extra : r;
}

GateOutcome CooperativeKf::Judge(const Eigen::Vector2d& d, double reading, double variance) const {
  if (!d.allFinite() || !std::isfinite(reading)) return GateOutcome::kUnusable;
  if (!(o_.gate_sigma > 0) || steps_ == 0) return GateOutcome::kPass;
  const Eigen::Matrix<double, 1, kStates> h = ObservationRow(d);
  const double nu = reading - h.dot(x_);
  const double s = h.dot(P_ * h.transpose()) + variance;
  return nu * nu <= o_.gate_sigma * o_.gate_sigma * s ? GateOutcome::kPass : GateOutcome::kFail;
}

void CooperativeKf::UpdateScalar(const Eigen::Vector2d& d, double reading, double R) {
  const Eigen::Matrix<double, 1, kStates> h = ObservationRow(d);  // (3)
  const double nu = reading - h.dot(x_);
  const VecX Ph = P_ * h.transpose();
  const double s = h.dot(Ph) + R;  // (4)
  if (!(s > 0) || !std::isfinite(s)) {
    ++status_.rejected_nonfinite;
    return;
  }
  const VecX K = Ph / s;  // (5)
  x_ += K * nu;
  // Joseph form for a rank-1 update: (I-Kh)P(I-Kh)' + K R K' = P - K(hP) - (hP)'K' + K (hPh') K' + K R K'.
  P_ = P_ - K * Ph.transpose() - Ph * K.transpose() + (s * K) * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
  ++status_.accepted;
}

CenterEstimate CooperativeKf::MakeEstimate(const Eigen::Vector2d& center, const VecX& x, const MatX& P, int step,
                                           double shift_m) const {
  // [q(k); q(k-1)] = T x with z(k-1) = z - ts z_t, g(k-1) = g - ts g_t, H(k-1) = H.
  using namespace kf_state;
  constexpr int kQ = kSpatial;  // rows of one q: z, gradient, Hessian
  Eigen::Matrix<double, 2 * kQ, kStates> T = Eigen::Matrix<double, 2 * kQ, kStates>::Zero();
  T.block<kQ, kSpatial>(0, kZ).setIdentity();
  T.block<kQ, kSpatial>(kQ, kZ).setIdentity();
  T(kQ + kZ, kZt) = -o_.ts_s;
  T(kQ + kZx, kZtx) = -o_.ts_s;
  T(kQ + kZy, kZty) = -o_.ts_s;
  const Eigen::Matrix<double, 2 * kQ, 1> q = T * x;
  CenterEstimate e;
  e.center = center;
  e.q_now = q.head<kQ>();
  e.q_prev = q.tail<kQ>();
  e.cov = T * P * T.transpose();
  e.z_t = x(kZt);
  e.z_t_std = std::sqrt(std::max(P(kZt, kZt), 0.0));
  e.step = step;
  e.shift_m = shift_m;
  e.has_prev = step > 0;
  return e;
}

void CooperativeKf::Publish(const Eigen::Vector2d& center) {
  if (SnapshotSeparatesZ(snapshot_info_)) {
    unseparated_run_ = 0;
  } else {
    ++unseparated_run_;
  }
  if (!identifiable()) ++status_.unidentifiable_steps;
  est_ = MakeEstimate(center, x_, P_, steps_, last_shift_m_);
  // Record this step for the smoother.
  smoother_.Filtered(steps_, x_, P_, center, last_shift_m_);
  smoothed_valid_ = smoother_.Smooth(steps_, &smoothed_);
}

void CooperativeKf::Step(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& readings,
                         const std::vector<double>& position_std) {
  // r_c^k = mean of the agents' positions (all reported positions, finite ones only).
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  int nc = 0;
  double zsum = 0.0;
  int nz = 0;
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!positions[i].allFinite()) continue;
    c += positions[i];
    ++nc;
    if (i < readings.size() && std::isfinite(readings[i])) {
      zsum += readings[i];
      ++nz;
    }
  }
  if (nc == 0) {  // nobody reported (e.g. every reading late in real time)
    status_.rejected_nonfinite += static_cast<long long>(positions.size());
    if (!initialized_) return;
    // Time still advances: predict in place and publish, so that one Step is always one filter
    // step (the smoother and the identifier pair consecutive steps ts_s apart).
    Begin(center_, 0.0);
    Publish(center_);
    return;
  }
  c /= nc;
  if (!initialized_ && nz == 0) {
    status_.rejected_nonfinite += static_cast<long long>(readings.size());
    return;
  }
  Begin(c, nz > 0 ? zsum / nz : 0.0);  // initialise on the first step, else predict to c
  // Gate against the prior: a reading is an outlier only if most of the formation agrees with
  // the prior (GateOverridden).
  const size_t n = std::min(positions.size(), readings.size());
  gate_.assign(n, GateOutcome::kPass);
  variance_.assign(n, noise_variance());
  int fails = 0, usable = 0;
  for (size_t i = 0; i < n; ++i) {
    // Each reading's variance from the prior, before any of this step's readings moved it.
    if (i < position_std.size()) variance_[i] = ReadingVariance(positions[i] - c, position_std[i]);
    gate_[i] = Judge(positions[i] - c, readings[i], variance_[i]);
    if (gate_[i] == GateOutcome::kUnusable) {
      ++status_.rejected_nonfinite;
      continue;
    }
    ++usable;
    AddSnapshotGeometry(Eigen::Vector2d(positions[i] - c));
    if (gate_[i] == GateOutcome::kFail) ++fails;
  }
  const bool override_gate = GateOverridden(fails, usable);
  if (override_gate) ++status_.gate_overridden;
  for (size_t i = 0; i < n; ++i) {
    if (gate_[i] == GateOutcome::kUnusable) continue;
    if (gate_[i] == GateOutcome::kFail && !override_gate) {
      ++status_.rejected_gate;
      continue;
    }
    UpdateScalar(positions[i] - c, readings[i], variance_[i]);
  }
  // Numerical fault: reset rather than publish garbage.
  bool ok = x_.allFinite() && P_.allFinite();
  for (int i = 0; ok && i < kStates; ++i) ok = P_(i, i) > 0;
  if (!ok) {
    ++status_.resets;
    Initialize(c, nz > 0 ? zsum / nz : 0.0);
  }
  Publish(c);
}

Eigen::Matrix<double, 1, CooperativeKf::kStates> CooperativeKf::ObservationRow(const Eigen::Vector2d& d) {
  Eigen::Matrix<double, 1, kStates> h = Eigen::Matrix<double, 1, kStates>::Zero();
  h.head<kf_state::kSpatial>() = TaylorRow(d);
  return h;
}

void CooperativeKf::AddSnapshotGeometry(const Eigen::Vector2d& d) {
  const Eigen::Matrix<double, 1, 6> h = TaylorRow(d);
  snapshot_info_ += h.transpose() * h;
}

void CooperativeKf::Begin(const Eigen::Vector2d& center, double z0) {
  snapshot_info_.setZero();
  if (!initialized_) {
    Initialize(center, z0);
  } else {
    Predict(center);
    ++steps_;
  }
}

CooperativeKf::InformationStep::InformationStep(CooperativeKf* kf, const Eigen::Vector2d& center, double z0) : kf_(kf) {
  kf_->Begin(center, z0);
}

GateOutcome CooperativeKf::InformationStep::Gate(const Eigen::Vector2d& position, double reading) const {
  return kf_->Judge(position - kf_->center_, reading, kf_->noise_variance());
}

void CooperativeKf::InformationStep::Apply(const VecX& mean, const MatX& omega, const VecX& q, int readings_used) {
  CooperativeKf& f = *kf_;
  f.x_ = mean;
  const MatX S = MatX::Identity() + omega * f.P_;
  // (P^-1 + Omega)^-1 = P - P (I + Omega P)^-1 Omega P  (Woodbury: no inverse of P, whose
  // eigenvalues span many decades)
  const MatX Pn = f.P_ - f.P_ * S.partialPivLu().solve(omega * f.P_);
  f.x_ += Pn * (q - omega * f.x_);
  f.P_ = 0.5 * (Pn + Pn.transpose());
  f.status_.accepted += readings_used;
  // Numerical fault: reset rather than publish garbage.
  bool ok = f.x_.allFinite() && f.P_.allFinite();
  for (int i = 0; ok && i < kStates; ++i) ok = f.P_(i, i) > 0;
  if (!ok) {
    ++f.status_.resets;
    f.Initialize(f.center_, f.x_.allFinite() ? f.x_(kf_state::kZ) : 0.0);
  }
  f.Publish(f.center_);
}

}  // namespace coplan
