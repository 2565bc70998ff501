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
  std::string latency_out;
  app.add_flag("--rejoin", rejoin, "take up a running mission from the latest waypoint");
  app.add_option("--latency-out", latency_out,
                 "write the measurement -> waypoint latency (p50, p99, max ms) to this JSON file");
  std::string share_out;
  app.add_option("--share-out", share_out,
                 "consensus mode: write this agent's share's final theta-hat to this JSON file");
  int probe = 0;
  app.add_option("--probe-sensor", probe, "take N readings from agent.sensor (k30) and print them, without a mission")
      ->check(CLI::Range(1, 1000));
  return coplan::RunNodeMain(app, argc, argv, [&] {
    return probe > 0 ? coplan::ProbeAgentSensor(a, id, probe) : coplan::RunAgent(a, id, rejoin, latency_out, share_out);
  });
}
