// A truth field reconstructed from a static sensor-grid recording (the lab testbed of the paper):
// per frame, a C2 polyharmonic radial-basis interpolant (phi(r) = r^3 plus a linear polynomial,
// inputs normalised to the grid's extent) through the sensors' excess readings; between frames,
// cubic Hermite in time with finite-difference tangents (frames are irregular in time).
//
// The truth is physical: an excess over baseline is never negative, and no reconstruction
// exceeds what the sensors saw. The interpolant swings below zero between and beyond the
// sensors (to about -1000 ppm outside the lab recording's disc), so its value is clamped to
// [0, the largest reading of the frame(s) it interpolates]; where it is clamped its derivatives
// are those of the constant, zero.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "coplan/field_source.hpp"

namespace coplan {

struct SensorFrame {
  double t_s = 0;                // frame time on the scenario clock
  std::vector<double> excess;    // one per sensor (same order as the positions), units
  std::vector<double> held_out;  // one per held-out sensor (same order as holdout_positions)
};

struct SensorGridOptions {
  std::vector<Eigen::Vector2d> positions;  // sensor positions in the domain frame, m
  std::vector<SensorFrame> frames;         // time-ordered
  double smoothing = 0.0;                  // ridge added to the kernel diagonal (0 = interpolate)
  // Sensors withheld from the reconstruction (cross-validation), positions in the domain frame.
  std::vector<Eigen::Vector2d> holdout_positions;
  bool score_hull = true;  // score maps only inside the convex hull of `positions`
  bool IsValid(std::string* error) const;
};

class SensorGridField : public FieldSource {
 public:
  explicit SensorGridField(const SensorGridOptions& o);
  FieldSample Sample(double x, double y, double t) override;
  double ambient() const override { return 0.0; }
  bool Scored(double x, double y) const override { return !o_.score_hull || InsideHull(x, y); }
  std::vector<HeldOutReading> HeldOut(double t) const override;
  size_t frames() const { return coef_.size(); }
  double duration_s() const { return times_.back(); }
  // The reconstruction of frame n alone at (x, y) (clamped like Sample).
  FieldSample SampleFrame(size_t n, double x, double y) const;
  bool InsideHull(double x, double y) const;

 private:
  FieldSample Interpolant(size_t n, double x, double y) const;  // unclamped
  FieldSample At(double x, double y, double t) const;
  SensorGridOptions o_;
  Eigen::Vector2d center_;
  double scale_ = 1.0;                 // inputs u = (r - center) / scale
  std::vector<Eigen::Vector2d> u_;     // normalised sensor positions
  std::vector<Eigen::VectorXd> coef_;  // per frame: w (n) then a (3)
  std::vector<double> times_;
  std::vector<double> frame_max_;      // largest reading of each frame
  std::vector<Eigen::Vector2d> hull_;  // convex hull of the sensors, counter-clockwise
};

// The recording without sensor s (its holdouts dropped too).
SensorGridOptions WithoutSensor(const SensorGridOptions& o, size_t s);
// Leave-one-out errors of the reconstruction: [sensor][frame] = the reconstruction from all
// other sensors at that sensor - its reading, units (holdouts in `o` take no part).
std::vector<std::vector<double>> LeaveOneOutErrors(const SensorGridOptions& o);

}  // namespace coplan
