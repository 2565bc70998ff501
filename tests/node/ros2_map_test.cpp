// The map for ROS 2 tools (ros2_map.hpp): OccupancyGrid's cells and scale, GridMap's layout.
#include "coplan/ros2_map.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace coplan {
namespace {

// A 3 x 2 map: node (i, j) at (1 + 0.5 i, 2 + 0.5 j), value 10 i + j, std 0.1 of it.
wire::FieldMap Map() {
  wire::FieldMap m;
  m.stamp_ns = 1500000000LL;
  m.nx = 3;
  m.ny = 2;
  m.x0_m = 1;
  m.y0_m = 2;
  m.dx_m = m.dy_m = 0.5;
  for (uint32_t j = 0; j < m.ny; ++j)
    for (uint32_t i = 0; i < m.nx; ++i) {
      m.values.push_back(static_cast<float>(10 * i + j));
      m.std_values.push_back(static_cast<float>(i + 0.1 * j));
    }
  return m;
}

TEST(Ros2Map, AnOccupancyGridHasACellPerNodeScaledTo100) {
  wire::FieldMap m = Map();
  m.values[1] = NAN;  // node (1, 0): unknown
  wire::OccupancyGrid g;
  std::string why;
  ASSERT_TRUE(wire::ToOccupancyGrid(m, 0, "map", &g, &why)) << why;
  EXPECT_EQ(g.width, 3u);
  EXPECT_EQ(g.height, 2u);
  EXPECT_FLOAT_EQ(g.resolution, 0.5f);
  EXPECT_DOUBLE_EQ(g.origin.x, 0.75);  // half a cell before the first node
  EXPECT_DOUBLE_EQ(g.origin.y, 1.75);
  EXPECT_EQ(g.stamp.sec, 1);
  EXPECT_EQ(g.stamp.nanosec, 500000000u);
  // The largest value (21, node (2, 1)) is 100; the others in proportion; NaN unknown.
  EXPECT_EQ(g.data, (std::vector<int8_t>{0, -1, 95, 5, 52, 100}));
  ASSERT_TRUE(wire::ToOccupancyGrid(m, 10, "map", &g, &why));  // a full scale of 10: clipped above it
  EXPECT_EQ(g.data, (std::vector<int8_t>{0, -1, 100, 10, 100, 100}));
  m.dy_m = 0.4;
  EXPECT_FALSE(wire::ToOccupancyGrid(m, 0, "map", &g, &why));
  EXPECT_NE(why.find("not square"), std::string::npos) << why;
}

TEST(Ros2Map, AGridMapStoresItsLayersColumnMajorFromTheFarCorner) {
  const wire::FieldMap m = Map();
  wire::GridMap g;
  std::string why;
  ASSERT_TRUE(wire::ToGridMap(m, "map", &g, &why)) << why;
  EXPECT_EQ(g.layers, (std::vector<std::string>{"mean", "std"}));
  ASSERT_EQ(g.data.size(), 2u);
  EXPECT_DOUBLE_EQ(g.length_x, 1.5);
  EXPECT_DOUBLE_EQ(g.length_y, 1.0);
  EXPECT_DOUBLE_EQ(g.pose.x, 1.5);  // the centre: (1 + 0.5, 2 + 0.25)
  EXPECT_DOUBLE_EQ(g.pose.y, 2.25);
  const wire::Float32MultiArray& a = g.data[0];
  ASSERT_EQ(a.dim.size(), 2u);
  EXPECT_EQ(a.dim[0].label, "column_index");
  EXPECT_EQ(a.dim[0].size, 2u);  // columns along y
  EXPECT_EQ(a.dim[1].label, "row_index");
  EXPECT_EQ(a.dim[1].size, 3u);  // rows along x
  // Cell (row r, column c) at data[c * rows + r] is node (nx - 1 - r, ny - 1 - c): (0, 0) is the
  // node of largest x and y (value 21), row 2 column 1 the first node (value 0).
  EXPECT_FLOAT_EQ(a.data[0], 21);
  EXPECT_FLOAT_EQ(a.data[1 * 3 + 2], 0);
  EXPECT_FLOAT_EQ(a.data[0 * 3 + 2], 1);   // row 2 (i = 0), column 0 (j = 1)
  EXPECT_FLOAT_EQ(a.data[1 * 3 + 0], 20);  // row 0 (i = 2), column 1 (j = 0)
  EXPECT_FLOAT_EQ(g.data[1].data[0], 2.1f);
  wire::FieldMap no_std = m;
  no_std.std_values.clear();
  ASSERT_TRUE(wire::ToGridMap(no_std, "map", &g, &why));
  EXPECT_EQ(g.layers, std::vector<std::string>{"mean"});
}

}  // namespace
}  // namespace coplan
