// Fuzz target: a sensor-grid recording (CSV), optionally followed by a line "--" and a baseline
// CSV. Documented failure: ConfigError naming file:line. Invariant: a loaded recording samples
// finite numbers everywhere in its frames' span.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "coplan/sensor_grid_csv.hpp"

#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace coplan;
  std::string csv, baseline;
  fuzz::Split(std::string(reinterpret_cast<const char*>(data), size), "\n--\n", &csv, &baseline);
  config::SensorGrid cfg;
  cfg.set_csv(fuzz::WriteFile("grid.csv", csv.data(), csv.size()));
  if (!baseline.empty()) {
    cfg.set_baseline_csv(fuzz::WriteFile("baseline.csv", baseline.data(), baseline.size()));
  } else {
    cfg.set_baseline_window_s(5);
  }
  cfg.set_offset_x_m(0);
  cfg.set_offset_y_m(0);
  SensorGridOptions o;
  try {
    o = LoadSensorGrid(cfg, true);
  } catch (const ConfigError&) {
    return 0;
  }
  std::string why;
  if (!o.IsValid(&why)) {
    std::fprintf(stderr, "a loaded recording gave invalid options: %s\n", why.c_str());
    std::abort();
  }
  SensorGridField field(o);
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& p : o.positions) {
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  fuzz::ProbeField(&field, x0, x1, y0, y1, field.duration_s());
  return 0;
}
