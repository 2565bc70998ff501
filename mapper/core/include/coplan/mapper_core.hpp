// The mapper stage (what coplan-mapper runs and coplan-sim runs in-process): probe the map at
// every formation centre before injection, score it against a truth, fuse the formations'
// theta-hat, inject and advance.
#pragma once
#include <vector>

#include "coplan/cooperative_kf.hpp"
#include "coplan/field_source.hpp"
#include "coplan/observer.hpp"

namespace coplan {

// Information-weighted fusion of several formations' theta-hat (covariances as weights); with
// one formation it returns its theta-hat unchanged.
void CombineParameters(const std::vector<ThetaVec>& theta, const std::vector<ThetaMat>& cov, ThetaVec* out);
// Covariance of that fused theta-hat when each formation's true covariance is robust[f] (e.g.
// Rls::robust_covariance) while the fusion weighted by cov[f]: W (sum I_f robust_f I_f) W with
// I_f = cov_f^-1, W = (sum I_f)^-1 (= W itself when robust = cov), over the formations the fusion
// uses. With one formation, robust[0].
ThetaMat CombineRobustCovariance(const std::vector<ThetaVec>& theta, const std::vector<ThetaMat>& cov,
                                 const std::vector<ThetaMat>& robust);

struct MapScore {
  double rmse = 0, rmse_rel = 0;
  // The truth had no excess to score against (its excess RMS below kEmptyTruthRms, e.g. before
  // a leak starts): rmse_rel is undefined (NaN) and the step is left out of relative scores.
  bool empty_truth = false;
};
// Field units: a truth whose excess over ambient has an RMS below this has nothing to score a
// map against (no real field is that close to ambient and not at it).
constexpr double kEmptyTruthRms = 1e-9;
// RMSE of map against truth (same nodes), and relative to the RMS of the truth's excess over
// ambient (a map of ambient everywhere scores 1), over the nodes `scored` marks (all if null).
// A NaN or Inf in either, or no node scored, gives NaN scores; an empty truth (above) a NaN
// rmse_rel with empty_truth set.
MapScore ScoreGrid(const std::vector<double>& map, const std::vector<double>& truth, double ambient,
                   const std::vector<char>* scored = nullptr);
// The nodes of g where the truth scores a map (FieldSource::Scored), row-major.
std::vector<char> ScoredNodes(const GridGeometry& g, const FieldSource& truth);
// The same against the truth sampled on g at t (into scratch).
MapScore ScoreMap(const GridGeometry& g, const std::vector<double>& map, FieldSource* truth, double t_s,
                  std::vector<double>* scratch, const std::vector<char>* scored = nullptr);

Injection ToInjection(const CenterEstimate& e);

class MapperCore {
 public:
  MapperCore(const ObserverOptions& o, const std::vector<Term>& terms) : observer_(o), terms_(terms) {}
  FieldSample Probe(const Eigen::Vector2d& c) const { return observer_.Probe(c.x(), c.y()); }
  // The first call fixes the scored nodes (a truth's mask does not change).
  MapScore Score(FieldSource* truth, double t_s) {
    if (scored_.empty()) scored_ = ScoredNodes(observer_.geometry(), *truth);
    return ScoreMap(observer_.geometry(), observer_.values(), truth, t_s, &scratch_, &scored_);
  }
  const std::vector<char>& scored_nodes() const { return scored_; }
  // Injects every formation's estimate and advances with the fused theta-hat.
  void Advance(const std::vector<CenterEstimate>& estimates, const std::vector<ThetaVec>& theta,
               const std::vector<ThetaMat>& cov);
  const GlobalObserver& observer() const { return observer_; }
  // The truth on the map grid from the last Score() call.
  const std::vector<double>& truth_grid() const { return scratch_; }
  const ThetaVec& fused_theta() const { return fused_; }

 private:
  GlobalObserver observer_;
  std::vector<Term> terms_;
  std::vector<double> scratch_;
  std::vector<char> scored_;
  std::vector<Injection> injections_;
  ThetaVec fused_;
};

}  // namespace coplan
