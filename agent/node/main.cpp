#include <CLI/CLI.hpp>

#include "agent_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"One coplan agent: a sensor on a single-integrator robot", "coplan-agent"};
  coplan::NodeArgs a;
  int id = 0;
  bool rejoin = false;
  coplan::AddNodeOptions(app, &a);
  coplan::AddTruthFileOption(app, &a);
  app.add_option("--id", id, "global agent id (formations counted in order)")
      ->required()
      ->check(CLI::NonNegativeNumber);
  coplan::AgentOutputs out;
  app.add_flag("--rejoin", rejoin, "take up a running mission from the latest waypoint");
  app.add_option("--latency-out", out.latency,
                 "write the measurement -> waypoint latency (p50, p99, max ms) to this JSON file");
  app.add_option("--share-out", out.share,
                 "consensus mode: write this agent's share's final theta-hat (replicated: its replica's theta-hat "
                 "and std) to this JSON file");
  app.add_option("--out", out.replica_dir,
                 "replicated ensemble: write this agent's replica's trace.csv, summary.json and map.nc into DIR");
  bool no_figures = false;
  app.add_flag("--no-figures", no_figures, "replicated ensemble: no figures beside the replica's outputs");
  int probe = 0;
  app.add_option("--probe-sensor", probe, "take N readings from agent.sensor (k30) and print them, without a mission")
      ->check(CLI::Range(1, 1000));
  return coplan::RunNodeMain(app, argc, argv, [&] {
    out.figures = !no_figures;
    return probe > 0 ? coplan::ProbeAgentSensor(a, id, probe) : coplan::RunAgent(a, id, rejoin, out);
  });
}
