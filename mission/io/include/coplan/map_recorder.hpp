// DIR/map.nc: NetCDF-4 file with CF-1.8 metadata: map snapshots z_bar(time, y, x), the truth and
// the error where known, formation centres, agent tracks and theta-hat per step.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coplan/grid.hpp"

namespace coplan {

struct MapRecorderOptions {
  std::string path;      // e.g. DIR/map.nc
  std::string scenario;  // title
  std::string units = "ppm";
  GridGeometry grid;
  int steps = 0;  // per-step series length
  int formations = 1;
  int agents = 0;
  std::vector<std::string> terms;
  std::vector<double> theta_truth;  // NaN = unknown
  bool with_truth = true;
  bool with_std = false;  // z_std(time, y, x): the estimator's per-node standard deviation
  // source_density(time, y, x): where the source is, as a probability density (1/m^2)
  bool with_source = false;
};

class MapRecorder {
 public:
  explicit MapRecorder(const MapRecorderOptions& o);  // throws std::runtime_error naming the file
  ~MapRecorder();
  // One snapshot of the map (and the truth, if known) at time t.
  // std: the map's per-node standard deviation (written when with_std; may be null otherwise);
  // source: the source's place as a density on the map grid (written when with_source and given).
  void Snapshot(double t_s, const std::vector<double>& map, const std::vector<double>* truth,
                const std::vector<double>* stdev = nullptr, const std::vector<double>* source = nullptr);
  // The per-step series of step k.
  void Step(int k, double t_s, const std::vector<Eigen::Vector2d>& centers, const std::vector<Eigen::Vector2d>& agents,
            const std::vector<double>& theta);
  void Close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coplan
