// Reading a sensor-grid recording (../shared/data/README.md format) into the core's options:
// per frame baseline subtraction and clamping at zero, the offset into the domain, the clock.
#pragma once
#include "coplan/scenario.hpp"
#include "coplan/sensor_grid_field.hpp"

namespace coplan {
// The fewest sensors a truth is rebuilt from when some are held out: the interpolant's linear
// part takes 3, and with fewer than 6 the 24-sensor lab grid loses whole arms of its disc.
constexpr size_t kMinSensorsLeft = 6;
// Throws ConfigError naming the file, the line and why (or the key, for holdout). score_hull:
// score.mask = hull.
SensorGridOptions LoadSensorGrid(const config::SensorGrid& cfg, bool score_hull = true);
}  // namespace coplan
