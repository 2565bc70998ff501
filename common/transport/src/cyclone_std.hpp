// Plain ROS 2 standard messages (ros2_std.hpp) <-> Cyclone DDS's C types of idl/ros2_std.idl.
// Outgoing samples point into the plain struct (no copies); they live only during dds_write.
#pragma once
#include <string>
#include <vector>

#include "coplan/ros2_std.hpp"

#include "ros2_std.h"

namespace coplan {
namespace cyclone_std {

inline void ToVendor(const wire::Ros2Time& s, builtin_interfaces_msg_dds__Time_& d) {
  d.sec = s.sec;
  d.nanosec = s.nanosec;
}
inline void FromVendor(const builtin_interfaces_msg_dds__Time_& s, wire::Ros2Time& d) {
  d.sec = s.sec;
  d.nanosec = s.nanosec;
}
inline void ToVendor(const wire::Ros2Pose& s, geometry_msgs_msg_dds__Pose_& d) {
  d.position = {s.x, s.y, s.z};
  d.orientation = {s.qx, s.qy, s.qz, s.qw};
}
inline void FromVendor(const geometry_msgs_msg_dds__Pose_& s, wire::Ros2Pose& d) {
  d = {s.position.x, s.position.y, s.position.z, s.orientation.x, s.orientation.y, s.orientation.z, s.orientation.w};
}
inline void ToVendor(const wire::Twist& s, geometry_msgs_msg_dds__Twist_& d) {
  d.linear = {s.vx, s.vy, s.vz};
  d.angular = {s.wx, s.wy, s.wz};
}
inline void FromVendor(const geometry_msgs_msg_dds__Twist_& s, wire::Twist& d) {
  d = {s.linear.x, s.linear.y, s.linear.z, s.angular.x, s.angular.y, s.angular.z};
}
inline char* Out(const std::string& s) { return const_cast<char*>(s.c_str()); }
inline std::string In(const char* s) { return s ? s : ""; }
inline void ToVendor(const wire::Odometry& s, nav_msgs_msg_dds__Odometry_& d) {
  ToVendor(s.stamp, d.header.stamp);
  d.header.frame_id = Out(s.frame_id);
  d.child_frame_id = Out(s.child_frame_id);
  ToVendor(s.pose, d.pose.pose);
  std::copy(s.pose_covariance.begin(), s.pose_covariance.end(), d.pose.covariance);
  ToVendor(wire::Twist{s.vx, s.vy, s.vz, s.wx, s.wy, s.wz}, d.twist.twist);
  std::copy(s.twist_covariance.begin(), s.twist_covariance.end(), d.twist.covariance);
}
inline void FromVendor(const nav_msgs_msg_dds__Odometry_& s, wire::Odometry& d) {
  FromVendor(s.header.stamp, d.stamp);
  d.frame_id = In(s.header.frame_id);
  d.child_frame_id = In(s.child_frame_id);
  FromVendor(s.pose.pose, d.pose);
  std::copy(s.pose.covariance, s.pose.covariance + 36, d.pose_covariance.begin());
  wire::Twist t;
  FromVendor(s.twist.twist, t);
  d.vx = t.vx;
  d.vy = t.vy;
  d.vz = t.vz;
  d.wx = t.wx;
  d.wy = t.wy;
  d.wz = t.wz;
  std::copy(s.twist.covariance, s.twist.covariance + 36, d.twist_covariance.begin());
}
// GasSensor's fields past its header, which the C type names as the plain struct does.
template <class A, class B>
void CopyGasFields(const A& s, B& d) {
  d.technology = s.technology;
  d.manufacturer = s.manufacturer;
  d.mpn = s.mpn;
  d.raw = s.raw;
  d.raw_units = s.raw_units;
  d.raw_air = s.raw_air;
  d.calib_a = s.calib_a;
  d.calib_b = s.calib_b;
}
inline void ToVendor(const wire::GasSensor& s, olfaction_msgs_msg_dds__GasSensor_& d) {
  ToVendor(s.stamp, d.header.stamp);
  d.header.frame_id = Out(s.frame_id);
  CopyGasFields(s, d);
}
inline void FromVendor(const olfaction_msgs_msg_dds__GasSensor_& s, wire::GasSensor& d) {
  FromVendor(s.header.stamp, d.stamp);
  d.frame_id = In(s.header.frame_id);
  CopyGasFields(s, d);
}
inline void ToVendor(const wire::OccupancyGrid& s, nav_msgs_msg_dds__OccupancyGrid_& d) {
  ToVendor(s.stamp, d.header.stamp);
  d.header.frame_id = Out(s.frame_id);
  ToVendor(s.map_load_time, d.info.map_load_time);
  d.info.resolution = s.resolution;
  d.info.width = s.width;
  d.info.height = s.height;
  ToVendor(s.origin, d.info.origin);
  // int8 -> octet: the same byte, pointed at in place
  d.data._buffer = reinterpret_cast<uint8_t*>(const_cast<int8_t*>(s.data.data()));
  d.data._length = d.data._maximum = static_cast<uint32_t>(s.data.size());
  d.data._release = false;
}
inline void FromVendor(const nav_msgs_msg_dds__OccupancyGrid_& s, wire::OccupancyGrid& d) {
  FromVendor(s.header.stamp, d.stamp);
  d.frame_id = In(s.header.frame_id);
  FromVendor(s.info.map_load_time, d.map_load_time);
  d.resolution = s.info.resolution;
  d.width = s.info.width;
  d.height = s.info.height;
  FromVendor(s.info.origin, d.origin);
  d.data.assign(reinterpret_cast<const int8_t*>(s.data._buffer),
                reinterpret_cast<const int8_t*>(s.data._buffer) + s.data._length);
}

// A GridMap's nested sequences point into the plain struct and into these per-thread arrays,
// valid until the next GridMap is converted on the thread (dds_write serialises before it returns).
inline void ToVendor(const wire::GridMap& s, grid_map_msgs_msg_dds__GridMap_& d) {
  thread_local std::vector<char*> layers, basic;
  thread_local std::vector<std_msgs_msg_dds__Float32MultiArray_> arrays;
  thread_local std::vector<std::vector<std_msgs_msg_dds__MultiArrayDimension_>> dims;
  ToVendor(s.stamp, d.header.stamp);
  d.header.frame_id = Out(s.frame_id);
  d.info.resolution = s.resolution;
  d.info.length_x = s.length_x;
  d.info.length_y = s.length_y;
  ToVendor(s.pose, d.info.pose);
  auto strings = [](const std::vector<std::string>& from, std::vector<char*>& ptrs, dds_sequence_string& to) {
    ptrs.clear();
    for (const auto& x : from) ptrs.push_back(Out(x));
    to._buffer = ptrs.data();
    to._length = to._maximum = static_cast<uint32_t>(ptrs.size());
    to._release = false;
  };
  strings(s.layers, layers, d.layers);
  strings(s.basic_layers, basic, d.basic_layers);
  arrays.assign(s.data.size(), std_msgs_msg_dds__Float32MultiArray_{});
  dims.assign(s.data.size(), {});
  for (size_t i = 0; i < s.data.size(); ++i) {
    const wire::Float32MultiArray& a = s.data[i];
    for (const auto& m : a.dim) dims[i].push_back({Out(m.label), m.size, m.stride});
    arrays[i].layout.dim._buffer = dims[i].data();
    arrays[i].layout.dim._length = arrays[i].layout.dim._maximum = static_cast<uint32_t>(dims[i].size());
    arrays[i].layout.dim._release = false;
    arrays[i].layout.data_offset = a.data_offset;
    arrays[i].data._buffer = const_cast<float*>(a.data.data());
    arrays[i].data._length = arrays[i].data._maximum = static_cast<uint32_t>(a.data.size());
    arrays[i].data._release = false;
  }
  d.data._buffer = arrays.data();
  d.data._length = d.data._maximum = static_cast<uint32_t>(arrays.size());
  d.data._release = false;
  d.outer_start_index = s.outer_start_index;
  d.inner_start_index = s.inner_start_index;
}
inline void FromVendor(const grid_map_msgs_msg_dds__GridMap_& s, wire::GridMap& d) {
  FromVendor(s.header.stamp, d.stamp);
  d.frame_id = In(s.header.frame_id);
  d.resolution = s.info.resolution;
  d.length_x = s.info.length_x;
  d.length_y = s.info.length_y;
  FromVendor(s.info.pose, d.pose);
  auto strings = [](const dds_sequence_string& from, std::vector<std::string>& to) {
    to.clear();
    for (uint32_t i = 0; i < from._length; ++i) to.push_back(In(from._buffer[i]));
  };
  strings(s.layers, d.layers);
  strings(s.basic_layers, d.basic_layers);
  d.data.resize(s.data._length);
  for (uint32_t i = 0; i < s.data._length; ++i) {
    const std_msgs_msg_dds__Float32MultiArray_& a = s.data._buffer[i];
    wire::Float32MultiArray& o = d.data[i];
    o.dim.clear();
    for (uint32_t j = 0; j < a.layout.dim._length; ++j)
      o.dim.push_back(
          {In(a.layout.dim._buffer[j].label), a.layout.dim._buffer[j].size, a.layout.dim._buffer[j].stride});
    o.data_offset = a.layout.data_offset;
    o.data.assign(a.data._buffer, a.data._buffer + a.data._length);
  }
  d.outer_start_index = s.outer_start_index;
  d.inner_start_index = s.inner_start_index;
}

}  // namespace cyclone_std
}  // namespace coplan
