#include "coplan/mapper_stage.hpp"

#include <cmath>
#include <limits>

namespace coplan {

MapperStageOptions MapperStageFor(const ObserverOptions& observer, const std::vector<Term>& terms, EstimatorKind kind,
                                  const EnsembleOptions& ensemble, const SourceOptions& source, bool info_targets,
                                  double info_reach_m) {
  MapperStageOptions m;
  m.observer = observer;
  m.terms = terms;
  m.ensemble = kind == EstimatorKind::kEnsemble;
  m.ensemble_options = ensemble;
  m.source = kind == EstimatorKind::kSource;
  m.source_options = source;
  m.info_targets = info_targets;
  m.info_reach_m = info_reach_m;
  return m;
}

MapperStage::MapperStage(const MapperStageOptions& o) : o_(o), core_(o.observer, o.terms) {
  if (o.ensemble) {
    auto e = std::make_unique<EnsembleEstimator>(o.ensemble_options);
    ens_ = e.get();
    raw_ = std::move(e);
  } else if (o.source) {
    auto s = std::make_unique<SourceEstimator>(o.source_options);
    src_ = s.get();
    raw_ = std::move(s);
  }
  if (raw_) RefreshReadingMap();
}

MapperStage::MapperStage(const MapperStage& o)
    : o_(o.o_),
      core_(o.core_),
      raw_(o.raw_ ? o.raw_->Clone() : nullptr),
      map_(o.map_),
      std_(o.std_),
      std_ok_(o.std_ok_),
      holdout_(o.holdout_) {
  ens_ = dynamic_cast<EnsembleEstimator*>(raw_.get());
  src_ = dynamic_cast<SourceEstimator*>(raw_.get());
}

MapperStage& MapperStage::operator=(const MapperStage& o) {
  if (this == &o) return *this;
  // Into this stage's own storage where the estimator is of the same kind (a replica's
  // checkpoints are copied every step: no allocation then).
  if (!(raw_ && o.raw_ && raw_->CopyFrom(*o.raw_))) {
    raw_ = o.raw_ ? o.raw_->Clone() : nullptr;
    ens_ = dynamic_cast<EnsembleEstimator*>(raw_.get());
    src_ = dynamic_cast<SourceEstimator*>(raw_.get());
  }
  o_ = o.o_;
  core_ = o.core_;
  map_ = o.map_;
  std_ = o.std_;
  std_ok_ = o.std_ok_;
  holdout_ = o.holdout_;
  return *this;
}

void MapperStage::RefreshReadingMap() {
  raw_->MapOn(o_.observer.grid, &map_, nullptr);
  std_ok_ = false;
}

const std::vector<double>& MapperStage::map_std() const {
  if (raw_ && !std_ok_) {
    std::vector<double> mean;
    raw_->MapOn(o_.observer.grid, &mean, &std_);
    std_ok_ = true;
  }
  return std_;
}

FieldSample MapperStage::Probe(const Eigen::Vector2d& c) const {
  return raw_ ? raw_->Probe(c.x(), c.y()) : core_.Probe(c);
}

double HoldoutTally::Rmse(double se) const {
  return n > 0 ? std::sqrt(se / static_cast<double>(n)) : std::numeric_limits<double>::quiet_NaN();
}

MapScore MapperStage::Score(FieldSource* truth, double t_s) {
  const MapScore s = core_.Score(truth, t_s);  // also samples the truth onto the map grid
  const auto held = truth->HeldOut(t_s);
  holdout_.sensors = static_cast<int>(held.size());
  for (const auto& h : held) {
    const double m = Probe(Eigen::Vector2d(h.x, h.y)).z - truth->ambient();
    holdout_.se_map += (m - h.recorded) * (m - h.recorded);
    holdout_.se_spline += (h.reconstruction - h.recorded) * (h.reconstruction - h.recorded);
    holdout_.se_empty += h.recorded * h.recorded;
    ++holdout_.n;
  }
  if (!raw_) return s;
  const double ambient = ens_ ? o_.ensemble_options.ambient : o_.source_options.ambient;
  return ScoreGrid(map_, core_.truth_grid(), ambient, &core_.scored_nodes());
}

void MapperStage::Advance(const std::vector<CenterEstimate>& estimates, const std::vector<ThetaVec>& theta,
                          const std::vector<ThetaMat>& cov, const std::vector<RawReading>& readings) {
  if (!raw_) {
    core_.Advance(estimates, theta, cov);
    return;
  }
  raw_->Analyse(readings);
  raw_->Forecast();
  RefreshReadingMap();
}

ThetaVec MapperStage::theta() const { return raw_ ? raw_->theta() : core_.fused_theta(); }

ThetaVec MapperStage::FuseTheta(const std::vector<ThetaVec>& theta, const std::vector<ThetaMat>& cov) const {
  if (raw_) return raw_->theta();
  ThetaVec out;
  CombineParameters(theta, cov, &out);
  return out;
}

ThetaMat MapperStage::theta_covariance(const std::vector<ThetaVec>& theta, const std::vector<ThetaMat>& cov,
                                       const std::vector<ThetaMat>& robust) const {
  return raw_ ? raw_->theta_covariance() : CombineRobustCovariance(theta, cov, robust);
}

void MapperStage::SourceDensity(std::vector<double>* out) const {
  if (ens_) ens_->SourceDensity(o_.observer.grid, out);
  else out->clear();
}

Eigen::Vector2d MapperStage::InfoTarget(const Eigen::Vector2d& center) const {
  return ens_ && o_.info_targets ? ens_->InfoTarget(center, o_.info_reach_m) : center;
}

}  // namespace coplan
