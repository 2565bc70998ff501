// Reading a sensor-grid recording (../shared/data/README.md format) into the core's options:
// per frame baseline subtraction and clamping at zero, the offset into the domain, the clock.
#pragma once
#include "coplan/scenario.hpp"
#include "coplan/sensor_grid_field.hpp"

namespace coplan {
// Throws ConfigError naming the file, the line and why.
SensorGridOptions LoadSensorGrid(const config::SensorGrid& cfg);
}  // namespace coplan
