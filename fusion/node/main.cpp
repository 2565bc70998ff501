#include <CLI/CLI.hpp>

#include "fusion_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Cooperative Kalman filter and RLS of one coplan formation", "coplan-fusion"};
  coplan::NodeArgs a;
  int formation = 0;
  coplan::AddNodeOptions(app, &a);
  app.add_option("--formation", formation, "formation index")->check(CLI::NonNegativeNumber);
  return coplan::RunNodeMain(app, argc, argv, [&] { return coplan::RunFusion(a, formation); });
}
