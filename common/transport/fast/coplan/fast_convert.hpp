// Plain wire structs (messages.hpp) <-> Fast DDS's generated types, driven by the field lists:
// what the Fast DDS backend writes and reads, and what tests/dds/cdr_vendor_test.cpp hands Fast
// DDS's serializer to compare the project's CDR codec against.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "coplan/messages.hpp"

#include "coplan.h"
#include "coplan_msgs.h"

namespace coplan {
namespace fast {

template <class A, class B>
void Copy(const A& from, B& to) {
  to = static_cast<B>(from);
}
template <class T, size_t N>
void Copy(const std::array<T, N>& from, std::array<T, N>& to) {
  to = from;
}
template <class T>
void Copy(const std::vector<T>& from, std::vector<T>& to) {
  to = from;
}
inline void Copy(const std::string& from, std::string& to) { to = from; }

#define COPLAN_TO_FAST(T, n) Copy(src.n, dst.n());
#define COPLAN_FROM_FAST(T, n) Copy(src.n(), dst.n);
#define COPLAN_CONVERTERS(Type)                                                                                \
  inline void ToVendor(const wire::Type& src, coplan::msg::Type& dst) { COPLAN_FIELDS_##Type(COPLAN_TO_FAST) } \
  inline void FromVendor(const coplan::msg::Type& src, wire::Type& dst) { COPLAN_FIELDS_##Type(COPLAN_FROM_FAST) }
COPLAN_ALL_TYPES(COPLAN_CONVERTERS)
#undef COPLAN_CONVERTERS
// The same fields in ROS 2's types (--naming ros2; ros2/coplan_msgs).
#define COPLAN_CONVERTERS(Type)                                                         \
  inline void ToVendor(const wire::Type& src, coplan_msgs::msg::dds_::Type##_& dst) {   \
    COPLAN_FIELDS_##Type(COPLAN_TO_FAST)                                                \
  }                                                                                     \
  inline void FromVendor(const coplan_msgs::msg::dds_::Type##_& src, wire::Type& dst) { \
    COPLAN_FIELDS_##Type(COPLAN_FROM_FAST)                                              \
  }
COPLAN_ALL_TYPES(COPLAN_CONVERTERS)
#undef COPLAN_CONVERTERS
#undef COPLAN_FROM_FAST
#undef COPLAN_TO_FAST

}  // namespace fast
}  // namespace coplan
