#include "coplan/ros2_std.hpp"

#include <cctype>

namespace coplan {
namespace wire {

Ros2Time ToRos2Time(long long ns) {
  Ros2Time t;
  if (ns <= 0) return t;
  t.sec = static_cast<int32_t>(ns / 1000000000LL);
  t.nanosec = static_cast<uint32_t>(ns % 1000000000LL);
  return t;
}

long long FromRos2Time(const Ros2Time& t) { return static_cast<long long>(t.sec) * 1000000000LL + t.nanosec; }

bool Odometry::operator==(const Odometry& o) const {
  return stamp == o.stamp && frame_id == o.frame_id && child_frame_id == o.child_frame_id && pose == o.pose &&
         pose_covariance == o.pose_covariance && vx == o.vx && vy == o.vy && vz == o.vz && wx == o.wx && wy == o.wy &&
         wz == o.wz && twist_covariance == o.twist_covariance;
}

bool GasSensor::operator==(const GasSensor& o) const {
  return stamp == o.stamp && frame_id == o.frame_id && technology == o.technology && manufacturer == o.manufacturer &&
         mpn == o.mpn && raw == o.raw && raw_units == o.raw_units && raw_air == o.raw_air && calib_a == o.calib_a &&
         calib_b == o.calib_b;
}

bool OccupancyGrid::operator==(const OccupancyGrid& o) const {
  return stamp == o.stamp && frame_id == o.frame_id && map_load_time == o.map_load_time && resolution == o.resolution &&
         width == o.width && height == o.height && origin == o.origin && data == o.data;
}

bool GridMap::operator==(const GridMap& o) const {
  return stamp == o.stamp && frame_id == o.frame_id && resolution == o.resolution && length_x == o.length_x &&
         length_y == o.length_y && pose == o.pose && layers == o.layers && basic_layers == o.basic_layers &&
         data == o.data && outer_start_index == o.outer_start_index && inner_start_index == o.inner_start_index;
}

uint8_t GasUnitsOf(const std::string& u) {
  if (u == "ppm") return kGasUnitsPpm;
  if (u == "ppb") return kGasUnitsPpb;
  if (u == "V" || u == "volt") return kGasUnitsVolt;
  if (u == "A" || u == "amp") return kGasUnitsAmp;
  if (u == "ohm") return kGasUnitsOhm;
  if (u == "ppm*m" || u == "ppm m") return kGasUnitsPpmXM;
  if (u == "degC" || u == "C") return kGasUnitsCentigrade;
  if (u == "%RH") return kGasUnitsRelativeHumidity;
  return kGasUnitsNotValid;
}

std::string GasUnitsName(uint8_t u) {
  switch (u) {
    case kGasUnitsUnknown:
      return "UNITS_UNKNOWN";
    case kGasUnitsVolt:
      return "UNITS_VOLT";
    case kGasUnitsAmp:
      return "UNITS_AMP";
    case kGasUnitsPpm:
      return "UNITS_PPM";
    case kGasUnitsPpb:
      return "UNITS_PPB";
    case kGasUnitsOhm:
      return "UNITS_OHM";
    case kGasUnitsPpmXM:
      return "UNITS_PPMxM";
    case kGasUnitsCentigrade:
      return "UNITS_CENTIGRADE";
    case kGasUnitsRelativeHumidity:
      return "UNITS_RELATIVEHUMIDITY";
    case kGasUnitsNotValid:
      return "UNITS_NOT_VALID";
    default:
      return "units " + std::to_string(u) + " (no GasSensor constant)";
  }
}

std::string Ros2NameProblem(const std::string& name) {
  size_t start = 0;
  for (;;) {
    const size_t end = name.find('/', start);
    const std::string tok = name.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (tok.empty()) return "an empty name between slashes (or a leading or trailing '/')";
    if (std::isdigit(static_cast<unsigned char>(tok[0])))
      return "'" + tok + "' starts with a digit (ROS 2 names may not)";
    for (char c : tok)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_')
        return "'" + std::string(1, c) + "' is not a letter, digit or '_'";
    if (tok.find("__") != std::string::npos) return "'__' (ROS 2 reserves it)";
    if (end == std::string::npos) return "";
    start = end + 1;
  }
}

std::string Ros2Topic(const std::string& ns, const std::string& name) {
  return "rt/" + (ns.empty() ? std::string() : ns + "/") + name;
}

}  // namespace wire
}  // namespace coplan
