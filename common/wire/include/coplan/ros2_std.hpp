// The ROS 2 standard messages coplan speaks (idl/ros2_std.idl, which names their sources), as plain
// structs: what a robot's stack publishes (nav_msgs/Odometry, olfaction_msgs/GasSensor) and
// follows (geometry_msgs/Twist), and the map for ROS 2 tools (nav_msgs/OccupancyGrid). Their
// topics are ROS 2's (rt/<namespace>/<name>), whatever the mission's naming; the transport's
// standard-topic endpoints carry them (Participant::CreateStdWriter, CreateStdReader).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace coplan {
namespace wire {

struct Ros2Time {  // builtin_interfaces/Time
  int32_t sec = 0;
  uint32_t nanosec = 0;
  bool operator==(const Ros2Time& o) const { return sec == o.sec && nanosec == o.nanosec; }
};
// Nanoseconds since the epoch <-> ROS 2's time (sec may not be negative here: before 1970 is 0).
Ros2Time ToRos2Time(long long ns);
long long FromRos2Time(const Ros2Time& t);

struct Ros2Pose {  // geometry_msgs/Pose: position, orientation (a unit quaternion)
  double x = 0, y = 0, z = 0;
  double qx = 0, qy = 0, qz = 0, qw = 1;
  bool operator==(const Ros2Pose& o) const {
    return x == o.x && y == o.y && z == o.z && qx == o.qx && qy == o.qy && qz == o.qz && qw == o.qw;
  }
};

// nav_msgs/Odometry: the pose (in frame_id, the robot's odom frame) with its covariance (row-major
// 6 x 6 over x, y, z, roll, pitch, yaw), the twist (in child_frame_id) with its covariance.
struct Odometry {
  Ros2Time stamp;
  std::string frame_id, child_frame_id;
  Ros2Pose pose;
  std::array<double, 36> pose_covariance{};
  double vx = 0, vy = 0, vz = 0, wx = 0, wy = 0, wz = 0;
  std::array<double, 36> twist_covariance{};
  bool operator==(const Odometry& o) const;
};

// geometry_msgs/Twist: linear (m/s) and angular (rad/s) velocity, in the robot's base frame.
struct Twist {
  double vx = 0, vy = 0, vz = 0, wx = 0, wy = 0, wz = 0;
  bool operator==(const Twist& o) const {
    return vx == o.vx && vy == o.vy && vz == o.vz && wx == o.wx && wy == o.wy && wz == o.wz;
  }
};

// olfaction_msgs/GasSensor (MAPIRlab): one reading, raw in raw_units.
struct GasSensor {
  Ros2Time stamp;
  std::string frame_id;
  uint8_t technology = 0, manufacturer = 0, mpn = 0;
  double raw = 0;
  uint8_t raw_units = 0;
  double raw_air = 0, calib_a = 0, calib_b = 0;
  bool operator==(const GasSensor& o) const;
};
// GasSensor's constants (olfaction_msgs/msg/GasSensor.msg).
constexpr uint8_t kGasTechUnknown = 0;  // GasSensor has no NDIR constant: a simulated K30 says unknown
constexpr uint8_t kGasUnitsUnknown = 0, kGasUnitsVolt = 1, kGasUnitsAmp = 2, kGasUnitsPpm = 3, kGasUnitsPpb = 4,
                  kGasUnitsOhm = 5, kGasUnitsPpmXM = 6, kGasUnitsCentigrade = 100, kGasUnitsRelativeHumidity = 101,
                  kGasUnitsNotValid = 255;
// The GasSensor units of a scenario's field units ("ppm" -> kGasUnitsPpm); kGasUnitsNotValid for
// units GasSensor has no constant for. And the name of a GasSensor units constant.
uint8_t GasUnitsOf(const std::string& field_units);
std::string GasUnitsName(uint8_t units);

// nav_msgs/OccupancyGrid: a map of width x height cells of `resolution` m, row-major from the cell
// at `origin`; each cell -1 (unknown) or 0..100.
struct OccupancyGrid {
  Ros2Time stamp;
  std::string frame_id;
  Ros2Time map_load_time;
  float resolution = 0;
  uint32_t width = 0, height = 0;
  Ros2Pose origin;
  std::vector<int8_t> data;
  bool operator==(const OccupancyGrid& o) const;
};

// grid_map_msgs/GridMap (ANYbotics grid_map, ROS 2): named layers, each a column-major
// float matrix (std_msgs/Float32MultiArray) over cells of `resolution` m, the map's centre at pose.
struct MultiArrayDimension {  // std_msgs/MultiArrayDimension
  std::string label;
  uint32_t size = 0, stride = 0;
  bool operator==(const MultiArrayDimension& o) const {
    return label == o.label && size == o.size && stride == o.stride;
  }
};
struct Float32MultiArray {  // std_msgs/Float32MultiArray
  std::vector<MultiArrayDimension> dim;
  uint32_t data_offset = 0;
  std::vector<float> data;
  bool operator==(const Float32MultiArray& o) const {
    return dim == o.dim && data_offset == o.data_offset && data == o.data;
  }
};
struct GridMap {
  Ros2Time stamp;
  std::string frame_id;
  double resolution = 0, length_x = 0, length_y = 0;
  Ros2Pose pose;
  std::vector<std::string> layers, basic_layers;
  std::vector<Float32MultiArray> data;
  uint16_t outer_start_index = 0, inner_start_index = 0;
  bool operator==(const GridMap& o) const;
};

enum class StdKind { kOdometry, kTwist, kGasSensor, kOccupancyGrid, kGridMap };
constexpr int kStdKinds = 5;
template <class T>
struct StdTraits;
#define COPLAN_STD_TRAITS(Type, Name)                 \
  template <>                                         \
  struct StdTraits<Type> {                            \
    static constexpr StdKind kind = StdKind::k##Type; \
    static constexpr const char* type_name = Name;    \
  };
COPLAN_STD_TRAITS(Odometry, "nav_msgs::msg::dds_::Odometry_")
COPLAN_STD_TRAITS(Twist, "geometry_msgs::msg::dds_::Twist_")
COPLAN_STD_TRAITS(GasSensor, "olfaction_msgs::msg::dds_::GasSensor_")
COPLAN_STD_TRAITS(OccupancyGrid, "nav_msgs::msg::dds_::OccupancyGrid_")
COPLAN_STD_TRAITS(GridMap, "grid_map_msgs::msg::dds_::GridMap_")
#undef COPLAN_STD_TRAITS

// Empty when name is a ROS 2 name coplan accepts (tokens of [A-Za-z0-9_], each starting with a
// letter or '_', no "__", joined by '/', no leading or trailing '/'); else why not.
std::string Ros2NameProblem(const std::string& name);
// A ROS 2 topic's DDS name: "rt/" + ns + "/" + name ("rt/robot_0/odom"; no namespace: "rt/odom").
std::string Ros2Topic(const std::string& ns, const std::string& name);

}  // namespace wire
}  // namespace coplan
