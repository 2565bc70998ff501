#include "coplan/mapper_core.hpp"

#include <cmath>
#include <limits>

namespace coplan {

void CombineParameters(const std::vector<ThetaVec>& theta, const std::vector<ThetaMat>& cov, ThetaVec* out) {
  if (theta.size() == 1) {
    *out = theta[0];
    return;
  }
  const Eigen::Index m = theta[0].size();
  ThetaMat info = ThetaMat::Zero(m, m);
  ThetaVec b = ThetaVec::Zero(m);
  for (size_t f = 0; f < theta.size(); ++f) {
    Eigen::LLT<ThetaMat> llt(cov[f]);
    if (llt.info() != Eigen::Success || !theta[f].allFinite()) continue;
    const ThetaMat I = llt.solve(ThetaMat::Identity(m, m));
    info += I;
    b += I * theta[f];
  }
  Eigen::LLT<ThetaMat> llt(info);
  *out = llt.info() == Eigen::Success ? ThetaVec(llt.solve(b)) : theta[0];
}

ThetaMat CombineRobustCovariance(const std::vector<ThetaVec>& theta, const std::vector<ThetaMat>& cov,
                                 const std::vector<ThetaMat>& robust) {
  if (cov.size() == 1) return robust[0];
  const Eigen::Index m = cov[0].rows();
  ThetaMat info = ThetaMat::Zero(m, m), mid = ThetaMat::Zero(m, m);
  for (size_t f = 0; f < cov.size(); ++f) {
    Eigen::LLT<ThetaMat> llt(cov[f]);
    if (llt.info() != Eigen::Success || !theta[f].allFinite()) continue;  // as CombineParameters
    const ThetaMat I = llt.solve(ThetaMat::Identity(m, m));
    info += I;
    mid += I * robust[f] * I;
  }
  Eigen::LLT<ThetaMat> llt(info);
  if (llt.info() != Eigen::Success) return robust[0];
  const ThetaMat W = llt.solve(ThetaMat::Identity(m, m));
  return W * mid * W;
}

MapScore ScoreGrid(const std::vector<double>& map, const std::vector<double>& truth, double ambient,
                   const std::vector<char>* scored) {
  double se = 0, sx = 0;
  size_t n = 0;
  for (size_t c = 0; c < map.size(); ++c) {
    if (scored && !(*scored)[c]) continue;
    const double z = truth[c];
    const double d = map[c] - z;
    se += d * d;
    sx += (z - ambient) * (z - ambient);
    ++n;
  }
  MapScore s;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (n == 0 || !std::isfinite(se) || !std::isfinite(sx)) {
    s.rmse = s.rmse_rel = nan;  // a NaN or overflow anywhere makes no score, never a perfect one
    return s;
  }
  s.rmse = std::sqrt(se / static_cast<double>(n));
  const double rms = std::sqrt(sx / static_cast<double>(n));
  s.empty_truth = !(rms >= kEmptyTruthRms);
  s.rmse_rel = s.empty_truth ? nan : s.rmse / rms;
  return s;
}

std::vector<char> ScoredNodes(const GridGeometry& g, const FieldSource& truth) {
  std::vector<char> m(static_cast<size_t>(g.nx) * static_cast<size_t>(g.ny));
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      m[static_cast<size_t>(j) * static_cast<size_t>(g.nx) + static_cast<size_t>(i)] = truth.Scored(g.x(i), g.y(j));
  return m;
}

MapScore ScoreMap(const GridGeometry& g, const std::vector<double>& map, FieldSource* truth, double t,
                  std::vector<double>* scratch, const std::vector<char>* scored) {
  truth->SampleGrid(g, t, scratch);
  return ScoreGrid(map, *scratch, truth->ambient(), scored);
}

Injection ToInjection(const CenterEstimate& e) {
  Injection in;
  in.center = e.center;
  in.z = e.q_now(0);
  in.zx = e.q_now(1);
  in.zy = e.q_now(2);
  in.hxx = e.q_now(3);
  in.hxy = e.q_now(4);
  in.hyy = e.q_now(5);
  return in;
}

void MapperCore::Advance(const std::vector<CenterEstimate>& estimates, const std::vector<ThetaVec>& theta,
                         const std::vector<ThetaMat>& cov) {
  injections_.resize(estimates.size());
  for (size_t f = 0; f < estimates.size(); ++f) injections_[f] = ToInjection(estimates[f]);
  CombineParameters(theta, cov, &fused_);
  observer_.Step(terms_, fused_, injections_);
}

}  // namespace coplan
