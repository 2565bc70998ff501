#include <CLI/CLI.hpp>

#include "planner_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Motion law and formation control of one coplan formation", "coplan-planner"};
  coplan::NodeArgs a;
  int formation = 0;
  coplan::AddNodeOptions(app, &a);
  app.add_option("--formation", formation, "formation index")->check(CLI::NonNegativeNumber);
  return coplan::RunNodeMain(app, argc, argv, [&] { return coplan::RunPlanner(a, formation); });
}
