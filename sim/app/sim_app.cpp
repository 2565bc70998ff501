#include "coplan/sim_app.hpp"

#include <chrono>
#include <cmath>
#include <iostream>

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
  sum.steps = lo.steps;
  sum.terms = terms;
  sum.theta_truth = TruthTheta(sc);
  double rel_sum = 0;
  int rel_n = 0;
  const auto t0 = std::chrono::steady_clock::now();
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
  });
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sum.rmse_rel_mean = rel_n ? rel_sum / rel_n : NAN;
  const ThetaVec th = loop.FusedTheta();
  sum.theta_estimate.assign(th.data(), th.data() + th.size());
  long long gate = 0, nonfinite = 0;
  for (size_t f = 0; f < lo.formations.size(); ++f) {
    gate += loop.kf(f).status().rejected_gate;
    nonfinite += loop.kf(f).status().rejected_nonfinite;
  }
  sum.extra = {{"formations", static_cast<double>(lo.formations.size())},
               {"rejected_gate", static_cast<double>(gate)},
               {"rejected_nonfinite", static_cast<double>(nonfinite)}};
  trace.Flush();
  WriteSummary(a.out, sum);
  if (!a.quiet) std::cerr << "wrote " << a.out << "/trace.csv and " << a.out << "/summary.json\n";
  return 0;
}

}  // namespace coplan
