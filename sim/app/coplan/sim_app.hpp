#pragma once
#include <string>
#include <vector>

namespace coplan {
struct SimArgs {
  std::string config, out;
  std::vector<std::string> overrides;
  bool quiet = false;
  bool no_figures = false;
};
// Loads the scenario, runs the loop, writes DIR/trace.csv and DIR/summary.json.
int RunSim(const SimArgs& a);
}  // namespace coplan
