#include "coplan/sim_app.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>

#include "coplan/closed_loop.hpp"
#include "coplan/mission_config.hpp"
#include "coplan/process.hpp"
#include "coplan/run_recorder.hpp"

namespace coplan {
namespace {

// The formations' filter counters, summed (summary.json).
std::vector<std::pair<std::string, double>> FilterCounters(const ClosedLoop& loop, const LoopOptions& lo) {
  long long gate = 0, nonfinite = 0, unidentifiable = 0;
  for (size_t f = 0; f < lo.formations.size(); ++f) {
    gate += loop.kf(f).status().rejected_gate;
    nonfinite += loop.kf(f).status().rejected_nonfinite;
    unidentifiable += loop.kf(f).status().unidentifiable_steps;
  }
  return {{"formations", static_cast<double>(lo.formations.size())},
          {"rejected_gate", static_cast<double>(gate)},
          {"rejected_nonfinite", static_cast<double>(nonfinite)},
          {"unidentifiable_steps", static_cast<double>(unidentifiable)}};
}

}  // namespace

int RunSim(const SimArgs& a) {
  const config::Scenario sc = LoadScenario(a.config, a.overrides);
  const LoopOptions lo = ToLoopOptions(sc);
  auto truth = MakeFieldSource(sc);
  ClosedLoop loop(lo, truth.get(), truth.get());
  RunRecorder rec(sc, lo, lo.observer.grid, a.out, "coplan-sim", a.quiet);
  double map_min = INFINITY;  // lowest map value less ambient over the run (an excess must stay >= 0)
  const double ambient = sc.field().ambient();
  auto before_advance = [&](int k, double t) {
    for (double v : loop.map_values()) map_min = std::min(map_min, v - ambient);
    std::vector<Eigen::Vector2d> centers, agents;
    for (const auto& e : loop.estimates()) centers.push_back(e.center);
    for (size_t f = 0; f < lo.formations.size(); ++f)
      for (const auto& p : loop.agents(f)) agents.push_back(p);
    rec.MapStep(k, t, centers, agents, loop.FusedTheta(), loop.map_values(), loop.truth_grid(), loop.map_std());
  };
  loop.Run(
      [&](const TraceRow& r) {
        rec.Row(r);
        if (r.formation == 0) rec.Progress(r.step, r.theta, r.rmse_rel);
      },
      before_advance);
  RunSummary& sum = rec.summary();
  ThetaMat robust_cov;
  const ThetaVec th = loop.FusedTheta(&robust_cov);
  SetTheta(th, robust_cov, &sum);
  sum.extra = FilterCounters(loop, lo);
  sum.extra.emplace_back("map_min_excess", map_min);
  AppendEstimatorStatus(loop.mapper(), &sum);
  AppendHoldout(loop.holdout(), &sum);
  if (lo.consensus) {
    double worst = 0;
    for (size_t f = 0; f < lo.formations.size(); ++f) worst = std::max(worst, loop.max_disagreement(f));
    sum.extra.emplace_back("consensus_max_disagreement_z", worst);
  }
  rec.Close();
  return rec.Report(!a.no_figures);
}

}  // namespace coplan
