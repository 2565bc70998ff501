// Figures of a run (DIR/fig_truth.png, fig_map.png, fig_theta.png, fig_rmse.png), drawn by
// coplan-figures (tools/figures.py: python3-matplotlib over DIR/map.nc, trace.csv, summary.json),
// which lands in the same directory as the calling program.
#pragma once
#include <string>

namespace coplan {
// Runs coplan-figures on DIR; throws std::runtime_error if it fails.
void WriteFigures(const std::string& dir, bool quiet);
}  // namespace coplan
