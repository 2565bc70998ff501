// coplan-sim: the whole closed loop in one process, no DDS (the reference the distributed
// run must reproduce). Shell only: config, outputs; the loop lives in coplan_sim_core.
#include <chrono>
#include <iostream>

#include <CLI/CLI.hpp>

#include "coplan/process.hpp"
#include "coplan/sim_app.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Runs a coplan scenario in one process (reference simulator)", "coplan-sim"};
  coplan::SimArgs args;
  app.add_option("--config", args.config, "scenario JSON file")->required()->check(CLI::ExistingFile);
  app.add_option("--out", args.out, "output directory (trace.csv, summary.json)")->required();
  app.add_option("--set", args.overrides, "override a scenario key: dotted.key=value (repeatable)");
  app.add_flag("--quiet", args.quiet, "no progress lines");
  app.add_flag("--no-figures", args.no_figures, "do not write DIR/fig_*.png");
  return coplan::RunMain(app, argc, argv, [&] { return coplan::RunSim(args); });
}
