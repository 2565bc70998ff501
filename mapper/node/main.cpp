#include <CLI/CLI.hpp>

#include "mapper_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Global observer of a coplan run: map, probes, scores", "coplan-mapper"};
  coplan::NodeArgs a;
  std::string out;
  coplan::AddNodeOptions(app, &a);
  coplan::AddTruthFileOption(app, &a);
  bool no_figures = false;
  app.add_option("--out", out, "output directory (trace.csv, summary.json, map.nc, fig_*.png)")->required();
  app.add_flag("--no-figures", no_figures, "do not write DIR/fig_*.png");
  return coplan::RunNodeMain(app, argc, argv, [&] { return coplan::RunMapper(a, out, no_figures); });
}
