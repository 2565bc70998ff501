// The map for ROS 2 tools (output.ros2_map_every): a FieldMap as nav_msgs/OccupancyGrid (RViz's
// map display, nav2) and as grid_map_msgs/GridMap (its mean and std as float layers).
#pragma once
#include <string>

#include "coplan/messages.hpp"
#include "coplan/ros2_std.hpp"

namespace coplan {
namespace wire {

// Each node a cell centred on it (the grid's origin the corner of cell (0, 0), half a cell before
// the first node), row-major from x0, y0 as the FieldMap; the values scaled to 0..100 over
// [0, full_scale] (full_scale <= 0: the map's own largest value; clipped), a non-finite one -1
// (unknown). False, with why, when the nodes are not square (dx != dy: a cell is a square).
bool ToOccupancyGrid(const FieldMap& m, double full_scale, const std::string& frame, OccupancyGrid* out,
                     std::string* why);

// Layers "mean" and, when the map has a std, "std" (the field's units), as grid_map stores them:
// column-major matrices whose row index runs along x and column index along y, both from the map's
// far corner (index (0, 0) is the cell of largest x and y); pose the map's centre; the layout's
// dimensions "column_index" and "row_index". False, with why, for nodes that are not square.
bool ToGridMap(const FieldMap& m, const std::string& frame, GridMap* out, std::string* why);

}  // namespace wire
}  // namespace coplan
