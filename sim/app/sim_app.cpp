#include "coplan/sim_app.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>

#include "coplan/closed_loop.hpp"
#include "coplan/figures.hpp"
#include "coplan/map_recorder.hpp"
#include "coplan/process.hpp"
#include "coplan/run_outputs.hpp"
#include "coplan/scenario.hpp"

namespace coplan {

int RunSim(const SimArgs& a) {
  const config::Scenario sc = LoadScenario(a.config, a.overrides);
  const LoopOptions lo = ToLoopOptions(sc);
  auto truth = MakeFieldSource(sc);
  ClosedLoop loop(lo, truth.get(), truth.get());
  const std::vector<std::string> terms = TermList(sc);
  TraceWriter trace(a.out, terms);
  RunSummary sum;
  sum.scenario = sc.name();
  sum.estimator = sc.estimator().kind();
  sum.score_mask = ScoreMask(sc);
  sum.steps = lo.steps;
  sum.terms = terms;
  sum.theta_truth = TruthTheta(sc);
  double rel_sum = 0;
  int rel_n = 0;
  MapRecorderOptions mo;
  mo.path = a.out + "/map.nc";
  mo.scenario = sc.name();
  mo.units = sc.output().units();
  mo.grid = lo.observer.grid;
  mo.steps = lo.steps;
  mo.formations = static_cast<int>(lo.formations.size());
  for (const auto& f : lo.formations) mo.agents += static_cast<int>(f.offsets.size());
  mo.terms = terms;
  mo.theta_truth = TruthTheta(sc);
  mo.with_std = lo.estimator != EstimatorKind::kPaper;
  MapRecorder rec(mo);
  const int every = sc.output().snapshot_every();
  std::vector<Eigen::Vector2d> centers, agents;
  const auto t0 = std::chrono::steady_clock::now();
  double map_min = INFINITY;  // lowest map value less ambient over the run (an excess must stay >= 0)
  const double ambient = sc.field().ambient();
  auto before_advance = [&](int k, double t) {
    for (double v : loop.map_values()) map_min = std::min(map_min, v - ambient);
    centers.clear();
    agents.clear();
    for (const auto& e : loop.estimates()) centers.push_back(e.center);
    for (size_t f = 0; f < lo.formations.size(); ++f)
      for (const auto& p : loop.agents(f)) agents.push_back(p);
    const ThetaVec th = loop.FusedTheta();
    rec.Step(k, t, centers, agents, std::vector<double>(th.data(), th.data() + th.size()));
    if (k % every == 0 || k + 1 == lo.steps) rec.Snapshot(t, loop.map_values(), &loop.truth_grid(), &loop.map_std());
  };
  loop.Run([&](const TraceRow& r) {
    trace.Write(r);
    if (r.formation == 0) {
      if (r.step == 0) sum.rmse_initial = r.rmse;
      sum.rmse_final = r.rmse;
      sum.rmse_final_rel = r.rmse_rel;
      rel_sum += r.rmse_rel;
      ++rel_n;
      if (!a.quiet && (r.step % 100 == 0 || r.step + 1 == lo.steps)) {
        std::cerr << "step " << r.step + 1 << "/" << lo.steps << " theta=";
        for (double t : r.theta) std::cerr << t << " ";
        std::cerr << "rmse_rel=" << r.rmse_rel << "\n";
      }
    }
  }, before_advance);
  rec.Close();
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sum.rmse_rel_mean = rel_n ? rel_sum / rel_n : NAN;
  ThetaMat robust_cov;
  const ThetaVec th = loop.FusedTheta(&robust_cov);
  SetTheta(th, robust_cov, &sum);
  long long gate = 0, nonfinite = 0, unidentifiable = 0;
  for (size_t f = 0; f < lo.formations.size(); ++f) {
    gate += loop.kf(f).status().rejected_gate;
    nonfinite += loop.kf(f).status().rejected_nonfinite;
    unidentifiable += loop.kf(f).status().unidentifiable_steps;
  }
  sum.extra = {{"formations", static_cast<double>(lo.formations.size())},
               {"rejected_gate", static_cast<double>(gate)},
               {"rejected_nonfinite", static_cast<double>(nonfinite)},
               {"unidentifiable_steps", static_cast<double>(unidentifiable)},
               {"map_min_excess", map_min}};
  AppendEstimatorStatus(loop.mapper(), &sum);
  AppendHoldout(loop.holdout(), &sum);
  if (lo.consensus) {
    double worst = 0;
    for (size_t f = 0; f < lo.formations.size(); ++f) worst = std::max(worst, loop.max_disagreement(f));
    sum.extra.emplace_back("consensus_max_disagreement_z", worst);
  }
  trace.Flush();
  WriteSummary(a.out, sum);
  for (const std::string& w : UnidentifiedTerms(sum)) std::cerr << "coplan-sim: warning: " << w << "\n";
  if (!a.quiet) std::cerr << "wrote " << a.out << "/trace.csv, summary.json and map.nc\n";
  if (sc.output().figures() && !a.no_figures) WriteFigures(a.out, a.quiet);
  if (const std::string why = ScoreFailure(sum); !why.empty()) {
    std::cerr << "coplan-sim: error: " << why << "\n";
    return kExitRuntime;
  }
  return kExitOk;
}

}  // namespace coplan
