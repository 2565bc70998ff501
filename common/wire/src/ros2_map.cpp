#include "coplan/ros2_map.hpp"

#include <algorithm>
#include <cmath>

namespace coplan {
namespace wire {

namespace {
// Square cells within this relative difference of dx and dy (the grid's spacings are computed
// from lx / (nx - 1) and ly / (ny - 1): equal in exact arithmetic for a square grid).
constexpr double kSquareTol = 1e-9;

bool Square(const FieldMap& m, std::string* why) {
  if (m.nx == 0 || m.ny == 0 || m.values.size() != static_cast<size_t>(m.nx) * m.ny) {
    if (why) *why = "the map has no values or not nx x ny of them";
    return false;
  }
  if (!(m.dx_m > 0) || std::abs(m.dx_m - m.dy_m) > kSquareTol * m.dx_m) {
    if (why)
      *why = "its nodes are not square (dx " + std::to_string(m.dx_m) + " m, dy " + std::to_string(m.dy_m) + " m)";
    return false;
  }
  return true;
}
}  // namespace

bool ToOccupancyGrid(const FieldMap& m, double full_scale, const std::string& frame, OccupancyGrid* out,
                     std::string* why) {
  if (!Square(m, why)) return false;
  double top = full_scale;
  if (!(top > 0)) {
    top = 0;
    for (float v : m.values)
      if (std::isfinite(v)) top = std::max(top, static_cast<double>(v));
  }
  OccupancyGrid g;
  g.stamp = ToRos2Time(m.stamp_ns);
  g.frame_id = frame;
  g.map_load_time = g.stamp;
  g.resolution = static_cast<float>(m.dx_m);
  g.width = m.nx;
  g.height = m.ny;
  g.origin.x = m.x0_m - 0.5 * m.dx_m;
  g.origin.y = m.y0_m - 0.5 * m.dy_m;
  g.data.resize(m.values.size());
  for (size_t i = 0; i < m.values.size(); ++i) {
    const double v = m.values[i];
    g.data[i] = !std::isfinite(v) ? int8_t{-1}
                : top > 0         ? static_cast<int8_t>(std::lround(100 * std::clamp(v / top, 0.0, 1.0)))
                                  : int8_t{0};
  }
  *out = std::move(g);
  return true;
}

bool ToGridMap(const FieldMap& m, const std::string& frame, GridMap* out, std::string* why) {
  if (!Square(m, why)) return false;
  const uint32_t rows = m.nx, cols = m.ny;  // grid_map: rows along x, columns along y
  GridMap g;
  g.stamp = ToRos2Time(m.stamp_ns);
  g.frame_id = frame;
  g.resolution = m.dx_m;
  g.length_x = rows * m.dx_m;
  g.length_y = cols * m.dy_m;
  g.pose.x = m.x0_m + 0.5 * (m.nx - 1) * m.dx_m;
  g.pose.y = m.y0_m + 0.5 * (m.ny - 1) * m.dy_m;
  auto layer = [&](const std::vector<float>& v) {
    Float32MultiArray a;
    a.dim = {{"column_index", cols, rows * cols}, {"row_index", rows, rows}};
    a.data.resize(v.size());
    // Cell (r, c) holds node (nx - 1 - r, ny - 1 - c): index (0, 0) is the far corner.
    for (uint32_t c = 0; c < cols; ++c)
      for (uint32_t r = 0; r < rows; ++r)
        a.data[static_cast<size_t>(c) * rows + r] = v[static_cast<size_t>(cols - 1 - c) * m.nx + (rows - 1 - r)];
    return a;
  };
  g.layers.push_back("mean");
  g.data.push_back(layer(m.values));
  if (m.std_values.size() == m.values.size()) {
    g.layers.push_back("std");
    g.data.push_back(layer(m.std_values));
  }
  *out = std::move(g);
  return true;
}

}  // namespace wire
}  // namespace coplan
