#include "coplan/fusion_wire.hpp"

#include <iostream>

namespace coplan {

wire::CenterEstimate ToWire(const CenterEstimate& e, int formation, int step, long long stamp, uint32_t rejected,
                            const std::vector<int32_t>& lost) {
  wire::CenterEstimate w;
  w.formation_id = formation;
  w.step = step;
  w.stamp_ns = stamp;
  w.center_x_m = e.center.x();
  w.center_y_m = e.center.y();
  for (int i = 0; i < 6; ++i) {
    w.q_now[i] = e.q_now(i);
    w.q_prev[i] = e.q_prev(i);
  }
  int n = 0;
  for (int r = 0; r < 12; ++r)
    for (int c = r; c < 12; ++c) w.cov_upper[n++] = e.cov(r, c);
  w.z_t = e.z_t;
  w.z_t_std = e.z_t_std;
  w.shift_m = e.shift_m;
  w.has_prev = e.has_prev;
  w.valid = e.q_now.allFinite() && e.cov.allFinite();
  w.rejected_readings = rejected;
  w.lost_agents = lost;
  return w;
}

void ReportIdentifiability(const std::string& who, const CooperativeKf& kf, int k, bool* was) {
  if (kf.identifiable() == *was) return;
  *was = kf.identifiable();
  // One write: several processes share the terminal.
  std::cerr << (who + ": identification " + (*was ? "resumed" : "withheld") + " at step " + std::to_string(k) +
                (*was ? "\n" : " (the agents left are on one circle about the centre: z confounded with lap z)\n"));
}

bool FromWire(const wire::CenterEstimate& w, CenterEstimate* out) {
  if (!w.valid) return false;
  CenterEstimate e;
  e.center = Eigen::Vector2d(w.center_x_m, w.center_y_m);
  for (int i = 0; i < 6; ++i) {
    e.q_now(i) = w.q_now[i];
    e.q_prev(i) = w.q_prev[i];
  }
  int n = 0;
  for (int r = 0; r < 12; ++r)
    for (int c = r; c < 12; ++c) e.cov(r, c) = e.cov(c, r) = w.cov_upper[n++];
  e.z_t = w.z_t;
  e.z_t_std = w.z_t_std;
  e.shift_m = w.shift_m;
  e.has_prev = w.has_prev;
  e.step = w.step;
  if (!e.q_now.allFinite() || !e.cov.allFinite() || (e.has_prev && !e.q_prev.allFinite())) return false;
  *out = e;
  return true;
}

wire::Parameters ToWire(const Rls& rls, const std::vector<std::string>& terms, int formation, int step,
                        long long stamp) {
  wire::Parameters w;
  w.formation_id = formation;
  w.step = step;
  w.stamp_ns = stamp;
  for (size_t i = 0; i < terms.size(); ++i) w.terms += (i ? "," : "") + terms[i];
  const ThetaVec& th = rls.theta();
  const ThetaMat& c = rls.covariance();
  w.theta.assign(th.data(), th.data() + th.size());
  const ThetaMat cr = rls.robust_covariance();
  for (Eigen::Index r = 0; r < c.rows(); ++r)
    for (Eigen::Index q = 0; q < c.cols(); ++q) {
      w.cov.push_back(c(r, q));
      w.cov_robust.push_back(cr(r, q));
    }
  w.updates = static_cast<uint32_t>(rls.status().updates);
  w.valid = th.allFinite();
  return w;
}

bool FromWire(const wire::Parameters& w, ThetaVec* theta, ThetaMat* cov, ThetaMat* robust) {
  const Eigen::Index m = static_cast<Eigen::Index>(w.theta.size());
  const size_t mm = static_cast<size_t>(m * m);
  if (m < 1 || m > kMaxTerms || w.cov.size() != mm) return false;
  if (!w.cov_robust.empty() && w.cov_robust.size() != mm) return false;
  theta->resize(m);
  cov->resize(m, m);
  for (Eigen::Index i = 0; i < m; ++i) (*theta)(i) = w.theta[i];
  for (Eigen::Index r = 0; r < m; ++r)
    for (Eigen::Index c = 0; c < m; ++c) (*cov)(r, c) = w.cov[static_cast<size_t>(r * m + c)];
  if (robust) {
    // A publisher that sends no robust covariance: its plain one stands in.
    *robust = *cov;
    if (!w.cov_robust.empty())
      for (Eigen::Index r = 0; r < m; ++r)
        for (Eigen::Index c = 0; c < m; ++c) (*robust)(r, c) = w.cov_robust[static_cast<size_t>(r * m + c)];
    if (!robust->allFinite()) return false;
  }
  return theta->allFinite() && cov->allFinite();
}

wire::ConsensusMsg ToWire(const ConsensusPayload& p) {
  wire::ConsensusMsg w;
  int n = 0;
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) w.omega[static_cast<size_t>(n++)] = p.omega(r, c);
  for (int i = 0; i < 6; ++i) w.q[static_cast<size_t>(i)] = p.q(i);
  for (int i = 0; i < 9; ++i) w.mean[static_cast<size_t>(i)] = p.x(i);
  w.center_x_m = p.position.x();
  w.center_y_m = p.position.y();
  w.reading = p.reading;
  w.usable = p.usable;
  w.located = p.located;
  w.failed = p.failed;
  return w;
}

ConsensusPayload FromWire(const wire::ConsensusMsg& w) {
  ConsensusPayload p;
  int n = 0;
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) p.omega(r, c) = p.omega(c, r) = w.omega[static_cast<size_t>(n++)];
  for (int i = 0; i < 6; ++i) p.q(i) = w.q[static_cast<size_t>(i)];
  for (int i = 0; i < 9; ++i) p.x(i) = w.mean[static_cast<size_t>(i)];
  p.position = Eigen::Vector2d(w.center_x_m, w.center_y_m);
  p.reading = w.reading;
  p.usable = w.usable;
  p.located = w.located;
  p.failed = w.failed;
  return p;
}

}  // namespace coplan
