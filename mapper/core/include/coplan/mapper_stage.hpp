// The mapper's role stage, run by coplan-sim in-process and by coplan-mapper over DDS alike:
// the map of step k (probed at each formation centre and scored before step k's data), then the
// ingestion of step k and the advance to k+1, with the estimator the scenario chose:
//   paper:    the global observer (eq. 10) injected with each formation's CenterEstimate and
//             advanced with the formations' fused theta-hat (Parameters from fusion);
//   ensemble: the joint state-parameter ensemble (ensemble.hpp), fed the raw readings; its theta
//             mean and covariance replace the fused theta-hat, its spread gives the std map and
//             the planner's information targets (planner.law = info);
//   source:   the parametric release model (source_model.hpp), fed the raw readings, fitted to
//             all of them; its theta and covariance replace the fused theta-hat, its
//             delta-method std gives the std map.
#pragma once
#include <memory>
#include <vector>

#include "coplan/ensemble.hpp"
#include "coplan/mapper_core.hpp"
#include "coplan/mission_layout.hpp"
#include "coplan/source_model.hpp"

namespace coplan {

struct MapperStageOptions {
  ObserverOptions observer;  // the map grid (both estimators' output grid)
  std::vector<Term> terms = {Term::kLap};
  bool ensemble = false;  // estimator.kind = ensemble
  EnsembleOptions ensemble_options;
  bool source = false;  // estimator.kind = source
  SourceOptions source_options;
  bool info_targets = false;  // planner.law = info: compute a target per formation
  double info_reach_m = 1.0;
};

// The stage's options for the estimator of a mission (ensemble_options and source_options are
// kept whichever kind maps); info_reach_m > 0 turns the info law's targets on.
MapperStageOptions MapperStageFor(const ObserverOptions& observer, const std::vector<Term>& terms, EstimatorKind kind,
                                  const EnsembleOptions& ensemble, const SourceOptions& source, bool info_targets,
                                  double info_reach_m);

// The map against readings withheld from the truth (field.sensor_grid.holdout), over the run:
// squared errors summed over held-out sensors and steps, for the map, the truth's own static
// spline of the other sensors, and the empty map (ambient everywhere).
struct HoldoutTally {
  int sensors = 0;
  long long n = 0;
  double se_map = 0, se_spline = 0, se_empty = 0;
  double Rmse(double se) const;  // NaN when nothing was scored
};

class MapperStage {
 public:
  explicit MapperStage(const MapperStageOptions& o);
  // A copy of the whole stage, its estimator's state and random streams included.
  MapperStage(const MapperStage& o);
  MapperStage& operator=(const MapperStage& o);
  // Map of the current step (before its data): z-bar and gradient at a point.
  FieldSample Probe(const Eigen::Vector2d& c) const;
  // Scores the current map against the truth at t (the truth on the map grid is kept), over the
  // nodes the truth scores (score.mask), and at the truth's held-out sensors (holdout()).
  MapScore Score(FieldSource* truth, double t_s);
  const HoldoutTally& holdout() const { return holdout_; }
  // Puts back a tally (a replica replaying steps it scored live keeps the live scores).
  void KeepHoldout(const HoldoutTally& h) { holdout_ = h; }
  // Ingests step k and advances to k+1. estimates/theta/cov per formation (the fusion's);
  // readings: every agent's raw reading of step k, in agent-id order (the ensemble's input).
  void Advance(const std::vector<CenterEstimate>& estimates, const std::vector<ThetaVec>& theta,
               const std::vector<ThetaMat>& cov, const std::vector<RawReading>& readings);
  // The current map on the observer grid and its per-node std (empty for the paper's observer).
  const std::vector<double>& map() const { return raw_ ? map_ : core_.observer().values(); }
  const std::vector<double>& map_std() const;  // computed when first asked for in a step
  const std::vector<double>& truth_grid() const { return core_.truth_grid(); }
  // theta-hat the map uses: the fused formations' (paper) or the ensemble mean. cov: its
  // covariance (paper: the fusion's, combined; robust to correlated rows where given).
  ThetaVec theta() const;
  // theta-hat the map of the current step is advanced with, given the formations' theta-hat and
  // covariances of this step: the ensemble mean (raw-reading estimators), else their
  // information-weighted fusion (CombineParameters, what Advance uses). The one fusion rule of
  // coplan-sim and coplan-mapper.
  ThetaVec FuseTheta(const std::vector<ThetaVec>& theta, const std::vector<ThetaMat>& cov) const;
  ThetaMat theta_covariance(const std::vector<ThetaVec>& theta, const std::vector<ThetaMat>& cov,
                            const std::vector<ThetaMat>& robust) const;
  // Where the source is, as a density on the observer grid (1/m^2): the ensemble's identifier's
  // (EnsembleEstimator::SourceDensity); empty for the other estimators.
  void SourceDensity(std::vector<double>* out) const;
  // Information target for a formation at `center` (planner.law = info; else the centre).
  Eigen::Vector2d InfoTarget(const Eigen::Vector2d& center) const;
  const GlobalObserver& observer() const { return core_.observer(); }
  const EnsembleEstimator* ensemble() const { return ens_; }
  const SourceEstimator* source() const { return src_; }
  // The estimator is fed raw readings (ensemble, source), not the fusion's centre estimates.
  bool takes_readings() const { return raw_ != nullptr; }
  const GridGeometry& grid() const { return o_.observer.grid; }

 private:
  void RefreshReadingMap();
  MapperStageOptions o_;
  MapperCore core_;
  std::unique_ptr<ReadingEstimator> raw_;  // the ensemble or the source model, if chosen
  EnsembleEstimator* ens_ = nullptr;       // raw_ when it is the ensemble
  SourceEstimator* src_ = nullptr;         // raw_ when it is the source model
  std::vector<double> map_;
  mutable std::vector<double> std_;
  mutable bool std_ok_ = false;
  HoldoutTally holdout_;
};

}  // namespace coplan
