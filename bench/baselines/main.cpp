// coplan-baselines: what a user would pick instead of coplan, on the same scenario and seed,
// scored like coplan's map (relative RMSE over the map grid, final and time-averaged).
//   coplan-baselines --config FILE --out FILE.json [--method coplan|tps|grid_kf|gp|gp_fixed ...] [--set k=v ...]
// gp: hyperparameters fitted by marginal likelihood (every --gp-refit-every steps), map clipped at ambient;
// gp_fixed: the earlier fixed-hyperparameter GP on the raw readings, kept for comparison.
// coplan's own closed loop runs in every case: it provides the path (agents' positions) that
// the grid Kalman filter and the Gaussian process see, with readings drawn from the same truth
// and noise level. The thin-plate spline sees the lab testbed's 24 fixed sensors instead.
#include <chrono>
#include <fstream>
#include <iostream>
#include <map>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "coplan/baselines.hpp"
#include "coplan/closed_loop.hpp"
#include "coplan/mission_config.hpp"
#include "coplan/process.hpp"
#include "coplan/sensor_grid_csv.hpp"

namespace coplan {
namespace {

struct Args {
  std::string config, out, layout;
  std::vector<std::string> sets, methods = {"coplan", "tps", "grid_kf", "gp", "gp_fixed"};
  int grid_kf_nodes = 41;
  int gp_every = 10;
  int gp_refit_every = 50;
};

struct Tally {
  double sum_rel = 0, final_rel = 0, seconds = 0;
  int scored = 0, steps = 0;
  void Add(double rel) {
    sum_rel += rel;
    final_rel = rel;
    ++scored;
  }
};

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

int Run(const Args& a) {
  const config::Scenario sc = LoadScenario(a.config, a.sets);
  const LoopOptions lo = ToLoopOptions(sc);
  std::map<std::string, bool> want;
  for (const auto& m : a.methods) {
    if (m != "coplan" && m != "tps" && m != "grid_kf" && m != "gp" && m != "gp_fixed")
      throw InputError("--method " + m + ": unknown (coplan, tps, grid_kf, gp, gp_fixed)");
    want[m] = true;
  }
  if (want.count("tps") && a.layout.empty())
    throw InputError("--method tps needs --layout (a sensor_grid scenario file)");
  const GridGeometry& g = lo.observer.grid;
  auto truth = MakeFieldSource(sc);
  std::unique_ptr<baselines::StaticTps> tps;
  if (want.count("tps")) {
    const config::Scenario lay = LoadScenario(a.layout, {});
    if (lay.field().kind() != "sensor_grid")
      throw InputError("--layout " + a.layout + ": field.kind is not sensor_grid");
    tps = std::make_unique<baselines::StaticTps>(LoadSensorGrid(lay.field().sensor_grid()).positions, 0.0);
  }
  std::unique_ptr<baselines::GridKalmanFilter> gkf;
  GridGeometry kf_grid;
  if (want.count("grid_kf")) {
    baselines::GridKfOptions o;
    o.grid = kf_grid = GridGeometry::Spanning(sc.domain().lx_m(), sc.domain().ly_m(), a.grid_kf_nodes, a.grid_kf_nodes);
    o.ambient = truth->ambient();
    o.diffusivity = sc.field().diffusivity_m2_s();
    o.vx = sc.field().vx_m_s();
    o.vy = sc.field().vy_m_s();
    o.decay = sc.field().decay_1_s();
    o.ts_s = lo.ts_s;
    o.noise_std = std::max(lo.sensor.noise_std, 1e-3);
    std::string why;
    if (!o.IsValid(&why)) throw InputError("--grid-kf-nodes: " + why);
    gkf = std::make_unique<baselines::GridKalmanFilter>(o);
  }
  std::map<std::string, std::unique_ptr<baselines::SpaceTimeGp>> gps;
  for (const char* m : {"gp", "gp_fixed"}) {
    if (!want.count(m)) continue;
    baselines::GpOptions o;
    o.noise_std = std::max(lo.sensor.noise_std, 1e-3);
    o.ambient = truth->ambient();
    size_t agents = 0;
    for (const auto& f : lo.formations) agents += f.offsets.size();
    o.capacity = static_cast<int>(agents) * lo.steps;
    o.fit_hyperparameters = o.nonnegative = std::string(m) == "gp";
    gps[m] = std::make_unique<baselines::SpaceTimeGp>(o);
  }
  std::map<std::string, Tally> tally;
  GaussianStream noise(lo.seed * 7919u + 3u);  // the baselines' own readings, same noise level
  std::vector<double> map, coarse;
  ClosedLoop loop(lo, truth.get(), truth.get());
  std::vector<Eigen::Vector2d> pos;
  std::vector<double> rd;
  const auto t_all = Clock::now();
  double baseline_s = 0;
  auto score = [&](const std::string& m, const std::vector<double>& values, double seconds) {
    Tally& t = tally[m];
    const MapScore score = ScoreGrid(values, loop.truth_grid(), truth->ambient());
    if (!score.empty_truth) t.Add(score.rmse_rel);  // an empty truth has no relative score
    t.seconds += seconds;
    ++t.steps;
  };
  loop.Run(
      [&](const TraceRow& r) {
        if (r.formation == 0 && !r.truth_empty)
          tally["coplan"].Add(r.rmse_rel);  // the map score is per step, not per formation
      },
      [&](int k, double t) {
        const auto t_hook = Clock::now();
        pos.clear();
        rd.clear();
        for (size_t f = 0; f < lo.formations.size(); ++f)
          for (const auto& p : loop.agents(f)) {
            pos.push_back(p);
            rd.push_back(truth->Sample(p.x(), p.y(), t).z + lo.sensor.noise_std * noise.Next());
          }
        if (tps) {
          const auto t0 = Clock::now();
          std::vector<double> v;
          for (const auto& p : tps->positions())
            v.push_back(truth->Sample(p.x(), p.y(), t).z + lo.sensor.noise_std * noise.Next());
          tps->Fit(v);
          tps->EvaluateGrid(g, &map);
          score("tps", map, Since(t0));
        }
        if (gkf) {
          const auto t0 = Clock::now();
          gkf->Step(pos, rd);
          gkf->Map(&coarse);
          baselines::ResampleBilinear(kf_grid, coarse, g, &map);
          score("grid_kf", map, Since(t0));
        }
        for (auto& [m, gp] : gps) {
          const auto t0 = Clock::now();
          for (size_t i = 0; i < pos.size(); ++i) gp->Add(pos[i], t, rd[i]);
          // Refits on the data seen so far: early (step 25) and then every gp_refit_every steps
          // (default.json, final / time-averaged: every 25 steps 0.27 / 1.16, 50: 0.27 / 1.08, 100: 0.99 / 1.74).
          if (gp->options().fit_hyperparameters && (k == 25 || (k > 0 && k % a.gp_refit_every == 0)))
            gp->FitHyperparameters();
          double s = Since(t0);
          if (k % a.gp_every == 0 || k == lo.steps - 1) {  // the map costs O(cells x measurements)
            const auto t1 = Clock::now();
            gp->Solve();
            gp->PredictGrid(g, t, &map);
            s += Since(t1);
            score(m, map, s);
          } else {
            tally[m].seconds += s;
            ++tally[m].steps;
          }
        }
        baseline_s += Since(t_hook);
      });
  tally["coplan"].seconds = Since(t_all) - baseline_s;
  tally["coplan"].steps = lo.steps;
  const ThetaVec th = loop.FusedTheta();
  const std::vector<double> truth_theta = TruthTheta(sc);
  const std::vector<std::string> terms = TermList(sc);

  nlohmann::json j = {{"scenario", sc.name()}, {"steps", lo.steps}, {"seed", lo.seed}, {"planner_law", PlannerLaw(sc)}};
  for (const auto& m : a.methods) {
    const Tally& t = tally[m];
    nlohmann::json e = {{"final_rel", t.final_rel},
                        {"mean_rel", t.scored ? t.sum_rel / t.scored : NAN},
                        {"scored_steps", t.scored},
                        {"ms_per_step", t.steps ? 1e3 * t.seconds / t.steps : NAN},
                        {"theta_rel_error", nullptr}};
    if (m == "coplan" && !truth_theta.empty()) {
      for (size_t i = 0; i < terms.size(); ++i)
        e["theta_rel_error"][terms[i]] =
            truth_theta[i] != 0 ? (th(static_cast<Eigen::Index>(i)) - truth_theta[i]) / std::abs(truth_theta[i]) : NAN;
    }
    j["methods"][m] = e;
  }
  std::ofstream out(a.out);
  if (!out) throw std::runtime_error("cannot write " + a.out);
  out << j.dump(1) << "\n";
  std::cerr << "coplan-baselines: wrote " << a.out << "\n";
  return kExitOk;
}

}  // namespace
}  // namespace coplan

int main(int argc, char** argv) {
  CLI::App app{"Baseline estimators on a coplan scenario, scored like coplan's map", "coplan-baselines"};
  coplan::Args a;
  app.add_option("--config", a.config, "scenario JSON file")->required()->check(CLI::ExistingFile);
  app.add_option("--out", a.out, "JSON results file")->required();
  app.add_option("--set", a.sets, "override a scenario key: dotted.key=value (repeatable)");
  app.add_option("--method", a.methods, "coplan, tps, grid_kf, gp, gp_fixed (repeatable; default all)");
  app.add_option("--layout", a.layout, "sensor_grid scenario whose sensor positions the thin-plate spline uses")
      ->check(CLI::ExistingFile);
  app.add_option("--grid-kf-nodes", a.grid_kf_nodes, "nodes per side of the grid Kalman filter")
      ->check(CLI::Range(5, 61))
      ->capture_default_str();
  app.add_option("--gp-every", a.gp_every, "score the Gaussian process every this many steps")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--gp-refit-every", a.gp_refit_every, "refit the GP's hyperparameters every this many steps")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  return coplan::RunMain(app, argc, argv, [&] { return coplan::Run(a); });
}
