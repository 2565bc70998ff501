// Plain C++ mirrors of the IDL types in idl/coplan.idl: what application code sees. The
// per-vendor adapters convert to and from the generated types; nothing here includes DDS.
// Each type's fields are listed once (COPLAN_FIELDS_<Type>), and that list drives the
// declarations, the vendor conversions, equality and the JSON codec.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace coplan {
namespace wire {

using Quadratic6 = std::array<double, 6>;
using CovUpper78 = std::array<double, 78>;
using Info9 = std::array<double, 9>;
using Upper21 = std::array<double, 21>;
using Doubles = std::vector<double>;
using Floats = std::vector<float>;
using Int32s = std::vector<int32_t>;
using Uint64s = std::vector<uint64_t>;

// One wire field per X, as the IDL lists them (kept as written: clang-format 14 is not stable on
// these lists).
// clang-format off
#define COPLAN_FIELDS_Measurement(X)                                                                  \
  X(int32_t, agent_id) X(int32_t, formation_id) X(int32_t, step) X(int64_t, stamp_ns) X(double, x_m) \
  X(double, y_m) X(double, value) X(double, noise_std) X(bool, valid) X(double, pos_std_m)
#define COPLAN_FIELDS_AgentStatus(X)                                                                  \
  X(int32_t, agent_id) X(int32_t, formation_id) X(int32_t, step) X(int64_t, stamp_ns) X(double, x_m) \
  X(double, y_m) X(double, speed_limit_m_s) X(uint32_t, rejected_waypoints) X(uint32_t, missed_steps) \
  X(uint8_t, health)
#define COPLAN_FIELDS_CenterEstimate(X)                                                             \
  X(int32_t, formation_id) X(int32_t, step) X(int64_t, stamp_ns) X(double, center_x_m)             \
  X(double, center_y_m) X(Quadratic6, q_now) X(Quadratic6, q_prev) X(CovUpper78, cov_upper)        \
  X(double, z_t) X(double, z_t_std) X(double, shift_m) X(bool, has_prev) X(bool, valid) X(uint32_t, rejected_readings)        \
  X(Int32s, lost_agents) X(uint32_t, refused_readings) X(uint32_t, conflicting_readings)
#define COPLAN_FIELDS_Parameters(X)                                                                  \
  X(int32_t, formation_id) X(int32_t, step) X(int64_t, stamp_ns) X(std::string, terms) X(Doubles, theta) \
  X(Doubles, cov) X(Doubles, cov_robust) X(uint32_t, updates) X(bool, valid)
#define COPLAN_FIELDS_MapProbe(X)                                                                 \
  X(int32_t, formation_id) X(int32_t, step) X(int64_t, stamp_ns) X(double, x_m) X(double, y_m) \
  X(double, z_bar) X(double, z_bar_x) X(double, z_bar_y) X(bool, has_target) X(double, target_x_m) X(double, target_y_m)
#define COPLAN_FIELDS_FieldMap(X)                                                                       \
  X(int32_t, map_id) X(int32_t, step) X(int64_t, stamp_ns) X(uint32_t, nx) X(uint32_t, ny) X(double, x0_m) \
  X(double, y0_m) X(double, dx_m) X(double, dy_m) X(std::string, units) X(Floats, values) X(Floats, std_values)
#define COPLAN_FIELDS_Waypoint(X)                                                                    \
  X(int32_t, agent_id) X(int32_t, formation_id) X(int32_t, step) X(int64_t, stamp_ns) X(double, x_m) \
  X(double, y_m) X(double, max_speed_m_s)
#define COPLAN_FIELDS_ConsensusMsg(X)                                                                  \
  X(int32_t, agent_id) X(int32_t, formation_id) X(int32_t, step) X(int32_t, phase) X(int32_t, iteration)   \
  X(int64_t, stamp_ns) X(int32_t, degree) X(int32_t, live) X(Upper21, omega) X(Quadratic6, q) X(Info9, mean) X(double, center_x_m) \
  X(double, center_y_m) X(double, reading) X(double, usable) X(double, located) X(double, failed)
#define COPLAN_FIELDS_SensorReading(X) \
  X(int32_t, agent_id) X(int64_t, stamp_ns) X(double, value) X(double, noise_std) X(bool, valid)
#define COPLAN_FIELDS_Pose(X)                                                                          \
  X(int32_t, agent_id) X(int64_t, stamp_ns) X(double, x_m) X(double, y_m) X(double, heading_rad) X(double, cov_xx) \
  X(double, cov_xy) X(double, cov_yy) X(bool, valid)
#define COPLAN_FIELDS_MotionGoal(X) \
  X(int32_t, agent_id) X(int32_t, step) X(int64_t, stamp_ns) X(double, x_m) X(double, y_m) X(double, speed_limit_m_s)
#define COPLAN_FIELDS_ReplicaDigest(X) \
  X(int32_t, agent_id) X(int32_t, step) X(int64_t, stamp_ns) X(int32_t, first_step) X(Uint64s, digests) \
  X(uint32_t, words_per_step) X(Uint64s, used) X(Int32s, wanted) X(bool, wants_history)
#define COPLAN_FIELDS_ReplicaHistory(X) \
  X(int32_t, for_agent) X(int32_t, from_agent) X(int32_t, step) X(int64_t, stamp_ns) X(Int32s, steps) X(Int32s, agents) \
  X(Doubles, x_m) X(Doubles, y_m) X(Doubles, value) X(Doubles, noise_std) X(Int32s, valid)

// X-macro over all types: X(Type).
#define COPLAN_ALL_TYPES(X)                                                                           \
  X(Measurement) X(AgentStatus) X(CenterEstimate) X(Parameters) X(MapProbe) X(FieldMap) X(Waypoint) X(ConsensusMsg) \
  X(SensorReading) X(Pose) X(MotionGoal) X(ReplicaDigest) X(ReplicaHistory)
// clang-format on

#define COPLAN_DECLARE_FIELD(T, n) T n{};
#define COPLAN_EQ_FIELD(T, n) &&a.n == b.n
#define COPLAN_DECLARE_TYPE(Type)                                                                             \
  struct Type {                                                                                               \
    COPLAN_FIELDS_##Type(COPLAN_DECLARE_FIELD)                                                                \
  };                                                                                                          \
  inline bool operator==(const Type& a, const Type& b) { return true COPLAN_FIELDS_##Type(COPLAN_EQ_FIELD); } \
  inline bool operator!=(const Type& a, const Type& b) { return !(a == b); }
COPLAN_ALL_TYPES(COPLAN_DECLARE_TYPE)
#undef COPLAN_DECLARE_TYPE
#undef COPLAN_EQ_FIELD
#undef COPLAN_DECLARE_FIELD

enum class TopicKind {
  kMeasurement,
  kAgentStatus,
  kCenterEstimate,
  kParameters,
  kMapProbe,
  kFieldMap,
  kWaypoint,
  kConsensusMsg,
  kSensorReading,
  kPose,
  kMotionGoal,
  kReplicaDigest,
  kReplicaHistory
};
constexpr int kTopicKinds = 13;

template <class T>
struct Traits;
#define COPLAN_TRAITS(Type)                                         \
  template <>                                                       \
  struct Traits<Type> {                                             \
    static constexpr TopicKind kind = TopicKind::k##Type;           \
    static constexpr const char* type_name = "coplan::msg::" #Type; \
    static constexpr const char* topic = "coplan/" #Type;           \
  };
COPLAN_ALL_TYPES(COPLAN_TRAITS)
#undef COPLAN_TRAITS

// Whether a wire type has a step (the step window can apply to it; the robot stack's
// SensorReading and Pose have none).
template <class T, class = void>
struct HasStep : std::false_type {};
template <class T>
struct HasStep<T, std::void_t<decltype(T::step)>> : std::true_type {};

// Whether a wire type's samples name the agent that sends them (Measurement, AgentStatus,
// ConsensusMsg, ReplicaDigest by agent_id; ReplicaHistory by from_agent): such a sample is the
// sender's to write alone, so it travels in the sender's partition (qos.hpp, SenderNamed). The
// robot stack's SensorReading, Pose and MotionGoal name the agent they are for, not a sender.
template <class T>
struct NamesSender
    : std::integral_constant<bool, std::is_same<T, Measurement>::value || std::is_same<T, AgentStatus>::value ||
                                       std::is_same<T, ConsensusMsg>::value || std::is_same<T, ReplicaDigest>::value ||
                                       std::is_same<T, ReplicaHistory>::value> {};
template <class T>
int SenderOf(const T& s) {
  static_assert(NamesSender<T>::value, "the type names no sender");
  if constexpr (std::is_same<T, ReplicaHistory>::value) return s.from_agent;
  else return s.agent_id;
}

// Calls f(Type{}) for the plain type of kind k (one switch for every per-kind dispatch).
template <class F>
decltype(auto) VisitKind(TopicKind k, F&& f) {
  switch (k) {
#define COPLAN_VISIT_CASE(Type) \
  case TopicKind::k##Type:      \
    return f(Type{});
    COPLAN_ALL_TYPES(COPLAN_VISIT_CASE)
#undef COPLAN_VISIT_CASE
  }
  return f(Measurement{});  // unreachable: every kind has a case
}

// Topic and type names by kind; ParseTopic accepts "Measurement" or "coplan/Measurement".
const char* TopicName(TopicKind k);
const char* TypeName(TopicKind k);
bool ParseTopic(const std::string& name, TopicKind* k);

// AgentStatus.health (idl/coplan.idl).
enum AgentHealth : uint8_t {
  kHealthOk = 0,
  kHealthDegraded = 1,   // reserved: no process sends it today
  kHealthFailed = 2,     // reserved: no process sends it today
  kHealthRejoining = 3,  // restarted or fell behind: the fusion waits for this agent again
  kHealthLast = kHealthRejoining,
};

}  // namespace wire
}  // namespace coplan
