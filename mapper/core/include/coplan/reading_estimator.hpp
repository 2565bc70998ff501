// What the mapper stage asks of an estimator fed the agents' raw readings (estimator.kind =
// ensemble or source; the paper's observer is fed the fusion's centre estimates instead).
#pragma once
#include <memory>
#include <vector>

#include "coplan/grid.hpp"
#include "coplan/spline.hpp"
#include "coplan/terms.hpp"

namespace coplan {

// One agent's raw reading: where, what, and the noise std the estimator assumes for it.
struct RawReading {
  double x = 0, y = 0;   // m
  double value = 0;      // units
  double noise_std = 1;  // units, > 0
};

class ReadingEstimator {
 public:
  virtual ~ReadingEstimator() = default;
  // Ingests one step's readings (in order), then Forecast() advances the estimate by ts.
  virtual void Analyse(const std::vector<RawReading>& readings) = 0;
  virtual void Forecast() = 0;
  // Map of the current time: value and gradient at a point; the map (clipped at ambient where
  // the field is an excess) and its per-node std resampled onto g (stdev may be null).
  virtual FieldSample Probe(double x, double y) const = 0;
  virtual void MapOn(const GridGeometry& g, std::vector<double>* mean, std::vector<double>* stdev) const = 0;
  // theta in physical units and its covariance.
  virtual ThetaVec theta() const = 0;
  virtual ThetaMat theta_covariance() const = 0;
  // A copy of the whole estimator, its random streams included (a replica's checkpoint); and
  // the same into this one, reusing its storage (false when o is of another kind).
  virtual std::unique_ptr<ReadingEstimator> Clone() const = 0;
  virtual bool CopyFrom(const ReadingEstimator& o) = 0;
};

}  // namespace coplan
