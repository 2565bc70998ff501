// What every run writes, for coplan-sim and coplan-mapper alike: DIR/trace.csv (one row per
// formation and step), DIR/map.nc (the per-step series and the map snapshots), DIR/summary.json
// (the scores, theta-hat and the counters the caller adds), progress lines on stderr, and at the
// end the warnings, the figures and the exit status.
#pragma once
#include <chrono>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coplan/grid.hpp"
#include "coplan/map_recorder.hpp"
#include "coplan/mission_layout.hpp"
#include "coplan/run_outputs.hpp"
#include "coplan/scenario.hpp"

namespace coplan {

class RunRecorder {
 public:
  // program names the lines on stderr ("coplan-sim"); quiet: no progress or "wrote" line.
  // map_grid: the map's (observer.*). Opens the outputs (throws std::runtime_error naming the file).
  RunRecorder(const config::Scenario& sc, const MissionLayout& lo, const GridGeometry& map_grid,
              const std::string& out_dir, const std::string& program, bool quiet);

  // map.nc at step k (before injection): the series (formation centres, agent positions, the
  // theta-hat the map is advanced with) and, every output.snapshot_every steps and at the last,
  // a snapshot of the map, the truth on its grid, the map's std and the source's density (each
  // may be empty).
  void MapStep(int k, double t_s, const std::vector<Eigen::Vector2d>& centers,
               const std::vector<Eigen::Vector2d>& agents, const ThetaVec& theta, const std::vector<double>& map,
               const std::vector<double>& truth, const std::vector<double>& map_std,
               const std::vector<double>& source_density = {});
  // Whether MapStep(k) writes a snapshot (the map's std is read only then: computing it every
  // step cost the ensemble a resampling of every member per step).
  bool SnapshotAt(int k) const { return k % snapshot_every_ == 0 || k + 1 == steps_; }
  // One trace row; formation 0's rows carry the run's map score into the summary.
  void Row(const TraceRow& r);
  // A progress line of step k (every kProgressEvery steps and the last; in place on a terminal).
  void Progress(int k, const std::vector<double>& theta, double rmse_rel);
  static constexpr int kProgressEvery = 50;

  // The summary being built: scenario, estimator, mask, steps, terms and theta's truth are set;
  // the caller adds theta-hat (SetTheta) and its counters (extra).
  RunSummary& summary() { return sum_; }
  // Writes trace.csv, map.nc and summary.json (wall_s: since construction; the time-averaged
  // score over the rows written).
  void Close();
  // After Close: the warnings (terms not told from zero), the "wrote" line, the figures when the
  // scenario asks for them and figures is true; returns the exit status (kExitRuntime when the
  // map's score is no number, with the reason on stderr).
  int Report(bool figures);

 private:
  std::string out_dir_, program_;
  bool quiet_, tty_;
  int steps_, snapshot_every_;
  bool scenario_figures_;
  TraceWriter trace_;
  MapRecorder map_;
  GridGeometry map_grid_;
  Eigen::Vector2d map_peak_ = Eigen::Vector2d::Zero();
  bool has_map_peak_ = false;
  RunSummary sum_;
  double rel_sum_ = 0;
  int rel_n_ = 0;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace coplan
