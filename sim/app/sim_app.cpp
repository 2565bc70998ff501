#include "coplan/sim_app.hpp"

#include <algorithm>

#include "coplan/closed_loop.hpp"
#include "coplan/mission_config.hpp"
#include "coplan/pipeline_recorder.hpp"
#include "coplan/process.hpp"

namespace coplan {

int RunSim(const SimArgs& a) {
  const config::Scenario sc = LoadScenario(a.config, a.overrides);
  const LoopOptions lo = ToLoopOptions(sc);
  auto truth = MakeFieldSource(sc);
  ClosedLoop loop(lo, truth.get(), truth.get());
  PipelineRecorder rec(sc, lo, a.out, "coplan-sim", a.quiet);
  auto before_advance = [&](int k, double t) {
    std::vector<Eigen::Vector2d> agents;
    for (size_t f = 0; f < lo.formations.size(); ++f)
      for (const auto& p : loop.agents(f)) agents.push_back(p);
    rec.Map(loop.pipeline(), k, t, agents);
  };
  loop.Run([&](const TraceRow& r) { rec.Row(r); }, before_advance);
  std::vector<std::pair<std::string, double>> extra;
  if (lo.consensus) {
    double worst = 0;
    for (size_t f = 0; f < lo.formations.size(); ++f) worst = std::max(worst, loop.max_disagreement(f));
    extra.emplace_back("consensus_max_disagreement_z", worst);
  }
  return rec.Finish(loop.pipeline(), extra, !a.no_figures);
}

}  // namespace coplan
