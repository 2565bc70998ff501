#include "coplan/run_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <unistd.h>

#include "coplan/field_config.hpp"
#include "coplan/figures.hpp"
#include "coplan/process.hpp"
#include "coplan/scenario_defaults.hpp"

namespace coplan {
namespace {

MapRecorderOptions MapOptions(const config::Scenario& sc, const MissionLayout& lo, const GridGeometry& map_grid,
                              const std::string& out_dir) {
  MapRecorderOptions mo;
  mo.path = out_dir + "/map.nc";
  mo.scenario = sc.name();
  mo.units = sc.output().units();
  mo.grid = map_grid;
  mo.steps = lo.steps;
  mo.formations = static_cast<int>(lo.formations.size());
  mo.agents = static_cast<int>(AgentLayout(lo).size());
  mo.terms = TermList(sc);
  mo.theta_truth = TruthTheta(sc);
  mo.with_std = lo.estimator != EstimatorKind::kPaper;
  mo.with_source = lo.estimator == EstimatorKind::kEnsemble && sc.estimator().ensemble().identify();
  return mo;
}

}  // namespace

RunRecorder::RunRecorder(const config::Scenario& sc, const MissionLayout& lo, const GridGeometry& map_grid,
                         const std::string& out_dir, const std::string& program, bool quiet)
    : out_dir_(out_dir),
      program_(program),
      quiet_(quiet),
      tty_(!quiet && isatty(STDERR_FILENO)),
      steps_(lo.steps),
      snapshot_every_(sc.output().snapshot_every()),
      scenario_figures_(sc.output().figures()),
      trace_(out_dir, TermList(sc)),
      map_(MapOptions(sc, lo, map_grid, out_dir)),
      map_grid_(map_grid),
      t0_(std::chrono::steady_clock::now()) {
  sum_.scenario = sc.name();
  sum_.estimator = sc.estimator().kind();
  sum_.score_mask = ScoreMask(sc);
  sum_.truth_kind = sc.field().kind();
  if (sc.field().kind() == "pde") sum_.truth_solver = FiniteDifferenceTruth(sc) ? "finite_difference" : "exact";
  if (!quiet_) std::cerr << program_ << ": truth: " << DescribeTruth(sc) << "\n";
  sum_.steps = lo.steps;
  sum_.terms = TermList(sc);
  sum_.theta_truth = TruthTheta(sc);
  sum_.theta_plausible = PriorPlausibleRange(sc);
}

void RunRecorder::MapStep(int k, double t_s, const std::vector<Eigen::Vector2d>& centers,
                          const std::vector<Eigen::Vector2d>& agents, const ThetaVec& theta,
                          const std::vector<double>& map, const std::vector<double>& truth,
                          const std::vector<double>& map_std, const std::vector<double>& source_density) {
  map_.Step(k, t_s, centers, agents, std::vector<double>(theta.data(), theta.data() + theta.size()));
  if (SnapshotAt(k)) map_.Snapshot(t_s, map, &truth, &map_std, &source_density);
  if (k + 1 == steps_ && !map.empty()) {  // where the final map peaks (a simple source locator)
    const size_t at = static_cast<size_t>(std::max_element(map.begin(), map.end()) - map.begin());
    map_peak_ = {map_grid_.x(static_cast<int>(at) % map_grid_.nx), map_grid_.y(static_cast<int>(at) / map_grid_.nx)};
    has_map_peak_ = true;
  }
}

void RunRecorder::Row(const TraceRow& r) {
  trace_.Write(r);
  if (r.formation != 0) return;
  if (r.step == 0) sum_.rmse_initial = r.rmse;
  sum_.rmse_final = r.rmse;
  if (r.truth_empty) {  // nothing to score against: left out of the relative scores, counted
    ++sum_.steps_empty_truth;
    return;
  }
  sum_.rmse_final_rel = r.rmse_rel;
  rel_sum_ += r.rmse_rel;
  ++rel_n_;
}

void RunRecorder::Progress(int k, const std::vector<double>& theta, double rmse_rel) {
  if (quiet_ || !(tty_ || (k + 1) % kProgressEvery == 0 || k + 1 == steps_)) return;
  std::cerr << (tty_ ? "\r" : "") << "step " << k + 1 << "/" << steps_ << " theta=";
  for (size_t i = 0; i < theta.size(); ++i) std::cerr << (i ? "," : "") << theta[i];
  std::cerr << " rmse_rel=" << rmse_rel << (tty_ && k + 1 < steps_ ? "   " : "\n");
}

void RunRecorder::Close() {
  sum_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  sum_.rmse_rel_mean = rel_n_ > 0 ? rel_sum_ / rel_n_ : NAN;
  if (has_map_peak_) {
    sum_.extra.push_back({"map_peak_x_m", map_peak_.x()});
    sum_.extra.push_back({"map_peak_y_m", map_peak_.y()});
  }
  trace_.Flush();
  map_.Close();
  WriteSummary(out_dir_, sum_);
}

int RunRecorder::Report(bool figures) {
  for (const std::string& w : UnidentifiedTerms(sum_)) std::cerr << program_ << ": warning: " << w << "\n";
  if (sum_.steps_empty_truth > 0)
    std::cerr << program_ << ": note: the truth had no excess over ambient in " << sum_.steps_empty_truth << " of "
              << sum_.steps << " steps (before a release or a leak began); the relative map scores are over the "
              << sum_.steps - sum_.steps_empty_truth << " others\n";
  if (!quiet_) std::cerr << program_ << ": wrote " << out_dir_ << "/trace.csv, summary.json and map.nc\n";
  if (scenario_figures_ && figures) WriteFigures(out_dir_, quiet_);
  if (const std::string why = ScoreFailure(sum_); !why.empty()) {
    std::cerr << program_ << ": error: " << why << "\n";
    return kExitRuntime;
  }
  return kExitOk;
}

}  // namespace coplan
