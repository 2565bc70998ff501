// Plain ROS 2 standard messages (ros2_std.hpp) <-> Fast DDS's generated types of idl/ros2_std.idl.
#pragma once
#include "coplan/ros2_std.hpp"

#include "ros2_std.h"

namespace coplan {
namespace fast {

namespace ros2 {
namespace bi = builtin_interfaces::msg::dds_;
namespace gm = geometry_msgs::msg::dds_;
namespace nm = nav_msgs::msg::dds_;
namespace om = olfaction_msgs::msg::dds_;
namespace gmm = grid_map_msgs::msg::dds_;
namespace sm = std_msgs::msg::dds_;
}  // namespace ros2

inline void ToVendor(const wire::Ros2Time& s, ros2::bi::Time_& d) {
  d.sec(s.sec);
  d.nanosec(s.nanosec);
}
inline void FromVendor(const ros2::bi::Time_& s, wire::Ros2Time& d) {
  d.sec = s.sec();
  d.nanosec = s.nanosec();
}
inline void ToVendor(const wire::Ros2Pose& s, ros2::gm::Pose_& d) {
  d.position().x(s.x);
  d.position().y(s.y);
  d.position().z(s.z);
  d.orientation().x(s.qx);
  d.orientation().y(s.qy);
  d.orientation().z(s.qz);
  d.orientation().w(s.qw);
}
inline void FromVendor(const ros2::gm::Pose_& s, wire::Ros2Pose& d) {
  d.x = s.position().x();
  d.y = s.position().y();
  d.z = s.position().z();
  d.qx = s.orientation().x();
  d.qy = s.orientation().y();
  d.qz = s.orientation().z();
  d.qw = s.orientation().w();
}
inline void ToVendor(const wire::Twist& s, ros2::gm::Twist_& d) {
  d.linear().x(s.vx);
  d.linear().y(s.vy);
  d.linear().z(s.vz);
  d.angular().x(s.wx);
  d.angular().y(s.wy);
  d.angular().z(s.wz);
}
inline void FromVendor(const ros2::gm::Twist_& s, wire::Twist& d) {
  d.vx = s.linear().x();
  d.vy = s.linear().y();
  d.vz = s.linear().z();
  d.wx = s.angular().x();
  d.wy = s.angular().y();
  d.wz = s.angular().z();
}
inline void ToVendor(const wire::Odometry& s, ros2::nm::Odometry_& d) {
  ToVendor(s.stamp, d.header().stamp());
  d.header().frame_id(s.frame_id);
  d.child_frame_id(s.child_frame_id);
  ToVendor(s.pose, d.pose().pose());
  d.pose().covariance(s.pose_covariance);
  ToVendor(wire::Twist{s.vx, s.vy, s.vz, s.wx, s.wy, s.wz}, d.twist().twist());
  d.twist().covariance(s.twist_covariance);
}
inline void FromVendor(const ros2::nm::Odometry_& s, wire::Odometry& d) {
  FromVendor(s.header().stamp(), d.stamp);
  d.frame_id = s.header().frame_id();
  d.child_frame_id = s.child_frame_id();
  FromVendor(s.pose().pose(), d.pose);
  d.pose_covariance = s.pose().covariance();
  wire::Twist t;
  FromVendor(s.twist().twist(), t);
  d.vx = t.vx, d.vy = t.vy, d.vz = t.vz, d.wx = t.wx, d.wy = t.wy, d.wz = t.wz;
  d.twist_covariance = s.twist().covariance();
}
inline void ToVendor(const wire::GasSensor& s, ros2::om::GasSensor_& d) {
  ToVendor(s.stamp, d.header().stamp());
  d.header().frame_id(s.frame_id);
  d.technology(s.technology);
  d.manufacturer(s.manufacturer);
  d.mpn(s.mpn);
  d.raw(s.raw);
  d.raw_units(s.raw_units);
  d.raw_air(s.raw_air);
  d.calib_a(s.calib_a);
  d.calib_b(s.calib_b);
}
inline void FromVendor(const ros2::om::GasSensor_& s, wire::GasSensor& d) {
  FromVendor(s.header().stamp(), d.stamp);
  d.frame_id = s.header().frame_id();
  d.technology = s.technology();
  d.manufacturer = s.manufacturer();
  d.mpn = s.mpn();
  d.raw = s.raw();
  d.raw_units = s.raw_units();
  d.raw_air = s.raw_air();
  d.calib_a = s.calib_a();
  d.calib_b = s.calib_b();
}
inline void ToVendor(const wire::OccupancyGrid& s, ros2::nm::OccupancyGrid_& d) {
  ToVendor(s.stamp, d.header().stamp());
  d.header().frame_id(s.frame_id);
  ToVendor(s.map_load_time, d.info().map_load_time());
  d.info().resolution(s.resolution);
  d.info().width(s.width);
  d.info().height(s.height);
  ToVendor(s.origin, d.info().origin());
  d.data().assign(s.data.begin(), s.data.end());  // int8 -> octet: the same byte
}
inline void FromVendor(const ros2::nm::OccupancyGrid_& s, wire::OccupancyGrid& d) {
  FromVendor(s.header().stamp(), d.stamp);
  d.frame_id = s.header().frame_id();
  FromVendor(s.info().map_load_time(), d.map_load_time);
  d.resolution = s.info().resolution();
  d.width = s.info().width();
  d.height = s.info().height();
  FromVendor(s.info().origin(), d.origin);
  d.data.resize(s.data().size());
  for (size_t i = 0; i < d.data.size(); ++i) d.data[i] = static_cast<int8_t>(s.data()[i]);
}

inline void ToVendor(const wire::Float32MultiArray& s, ros2::sm::Float32MultiArray_& d) {
  d.layout().dim().resize(s.dim.size());
  for (size_t i = 0; i < s.dim.size(); ++i) {
    d.layout().dim()[i].label(s.dim[i].label);
    d.layout().dim()[i].size(s.dim[i].size);
    d.layout().dim()[i].stride(s.dim[i].stride);
  }
  d.layout().data_offset(s.data_offset);
  d.data(s.data);
}
inline void FromVendor(const ros2::sm::Float32MultiArray_& s, wire::Float32MultiArray& d) {
  d.dim.resize(s.layout().dim().size());
  for (size_t i = 0; i < d.dim.size(); ++i)
    d.dim[i] = {s.layout().dim()[i].label(), s.layout().dim()[i].size(), s.layout().dim()[i].stride()};
  d.data_offset = s.layout().data_offset();
  d.data = s.data();
}
inline void ToVendor(const wire::GridMap& s, ros2::gmm::GridMap_& d) {
  ToVendor(s.stamp, d.header().stamp());
  d.header().frame_id(s.frame_id);
  d.info().resolution(s.resolution);
  d.info().length_x(s.length_x);
  d.info().length_y(s.length_y);
  ToVendor(s.pose, d.info().pose());
  d.layers(s.layers);
  d.basic_layers(s.basic_layers);
  d.data().resize(s.data.size());
  for (size_t i = 0; i < s.data.size(); ++i) ToVendor(s.data[i], d.data()[i]);
  d.outer_start_index(s.outer_start_index);
  d.inner_start_index(s.inner_start_index);
}
inline void FromVendor(const ros2::gmm::GridMap_& s, wire::GridMap& d) {
  FromVendor(s.header().stamp(), d.stamp);
  d.frame_id = s.header().frame_id();
  d.resolution = s.info().resolution();
  d.length_x = s.info().length_x();
  d.length_y = s.info().length_y();
  FromVendor(s.info().pose(), d.pose);
  d.layers = s.layers();
  d.basic_layers = s.basic_layers();
  d.data.resize(s.data().size());
  for (size_t i = 0; i < d.data.size(); ++i) FromVendor(s.data()[i], d.data[i]);
  d.outer_start_index = s.outer_start_index();
  d.inner_start_index = s.inner_start_index();
}

}  // namespace fast
}  // namespace coplan
