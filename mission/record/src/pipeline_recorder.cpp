#include "coplan/pipeline_recorder.hpp"

#include <algorithm>
#include <cmath>

namespace coplan {
namespace {

// The formations' filter counters, summed (summary.json).
std::vector<std::pair<std::string, double>> FilterCounters(const MissionPipeline& p) {
  long long gate = 0, nonfinite = 0, unidentifiable = 0;
  for (size_t f = 0; f < p.formations(); ++f) {
    gate += p.fusion(f).kf().status().rejected_gate;
    nonfinite += p.fusion(f).kf().status().rejected_nonfinite;
    unidentifiable += p.fusion(f).kf().status().unidentifiable_steps;
  }
  return {{"formations", static_cast<double>(p.formations())},
          {"rejected_gate", static_cast<double>(gate)},
          {"rejected_nonfinite", static_cast<double>(nonfinite)},
          {"unidentifiable_steps", static_cast<double>(unidentifiable)}};
}

}  // namespace

PipelineRecorder::PipelineRecorder(const config::Scenario& sc, const LoopOptions& lo, const std::string& out_dir,
                                   const std::string& program, bool quiet)
    : lo_(lo),
      ambient_(sc.field().ambient()),
      rec_(sc, lo, lo.observer.grid, out_dir, program, quiet),
      map_min_(INFINITY) {}

void PipelineRecorder::Map(const MissionPipeline& p, int k, double t_s, const std::vector<Eigen::Vector2d>& agents) {
  for (double v : p.mapper().map()) map_min_ = std::min(map_min_, v - ambient_);
  std::vector<Eigen::Vector2d> centers;
  for (const auto& e : p.estimates()) centers.push_back(e.center);
  static const std::vector<double> kNone;
  std::vector<double> source;
  if (rec_.SnapshotAt(k)) p.mapper().SourceDensity(&source);
  rec_.MapStep(k, t_s, centers, agents, p.FusedTheta(), p.mapper().map(), p.mapper().truth_grid(),
               rec_.SnapshotAt(k) ? p.mapper().map_std() : kNone, source);
}

void PipelineRecorder::Row(const TraceRow& r) {
  rec_.Row(r);
  if (r.formation == 0) rec_.Progress(r.step, r.theta, r.rmse_rel);
}

int PipelineRecorder::Finish(const MissionPipeline& p, const std::vector<std::pair<std::string, double>>& extra,
                             bool figures) {
  RunSummary& sum = rec_.summary();
  ThetaMat robust_cov;
  const ThetaVec th = p.FusedTheta(&robust_cov);
  SetTheta(th, robust_cov, &sum);
  sum.extra = FilterCounters(p);
  sum.extra.emplace_back("map_min_excess", map_min_);
  AppendEstimatorStatus(p.mapper(), &sum);
  AppendHoldout(p.mapper().holdout(), &sum);
  sum.extra.insert(sum.extra.end(), extra.begin(), extra.end());
  rec_.Close();
  return rec_.Report(figures);
}

}  // namespace coplan
