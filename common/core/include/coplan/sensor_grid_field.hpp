// A truth field reconstructed from a static sensor-grid recording (the lab testbed of the paper):
// per frame, a C2 polyharmonic radial-basis interpolant (phi(r) = r^3 plus a linear polynomial,
// inputs normalised to the grid's extent) through the sensors' excess readings; between frames,
// cubic Hermite in time with finite-difference tangents (frames are irregular in time).
#pragma once
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "coplan/field_source.hpp"

namespace coplan {

struct SensorFrame {
  double t_s = 0;              // frame time on the scenario clock
  std::vector<double> excess;  // one per sensor (same order as the positions), units
};

struct SensorGridOptions {
  std::vector<Eigen::Vector2d> positions;  // sensor positions in the domain frame, m
  std::vector<SensorFrame> frames;         // time-ordered
  double smoothing = 0.0;                  // ridge added to the kernel diagonal (0 = interpolate)
  bool IsValid(std::string* error) const;
};

class SensorGridField : public FieldSource {
 public:
  explicit SensorGridField(const SensorGridOptions& o);
  FieldSample Sample(double x, double y, double t) override;
  double ambient() const override { return 0.0; }
  size_t frames() const { return coef_.size(); }
  // The reconstruction of frame n alone at (x, y).
  FieldSample SampleFrame(size_t n, double x, double y) const;

 private:
  SensorGridOptions o_;
  Eigen::Vector2d center_;
  double scale_ = 1.0;                   // inputs u = (r - center) / scale
  std::vector<Eigen::Vector2d> u_;       // normalised sensor positions
  std::vector<Eigen::VectorXd> coef_;    // per frame: w (n) then a (3)
  std::vector<double> times_;
};

}  // namespace coplan
