#include "mapper_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Global observer of a coplan run: map, probes, scores", "coplan-mapper"};
  coplan::NodeArgs a;
  std::string out;
  coplan::AddNodeOptions(app, &a);
  app.add_option("--out", out, "output directory (trace.csv, summary.json)")->required();
  return coplan::RunMain(app, argc, argv, [&] { return coplan::RunMapper(a, out); });
}
