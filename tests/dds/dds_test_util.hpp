// Helpers for DDS tests: deterministic sample generators for every wire type.
#pragma once
#include <random>

#include "coplan/messages.hpp"

namespace coplan::testing {

class Filler {
 public:
  explicit Filler(uint64_t seed) : rng_(seed) {}
  template <class T>
  void operator()(T& v) {
    if constexpr (std::is_same_v<T, bool>) v = (rng_() & 1) != 0;
    else if constexpr (std::is_integral_v<T>) v = static_cast<T>(rng_() % 100);
    else if constexpr (std::is_floating_point_v<T>)
      v = static_cast<T>(std::uniform_real_distribution<double>(-1e3, 1e3)(rng_));
  }
  template <class T, size_t N>
  void operator()(std::array<T, N>& a) {
    for (auto& x : a) (*this)(x);
  }
  template <class T>
  void operator()(std::vector<T>& v) {
    v.resize(rng_() % 9);
    for (auto& x : v) (*this)(x);
  }
  void operator()(std::string& s) { s = "lap,z_x," + std::to_string(rng_() % 1000); }

 private:
  std::mt19937_64 rng_;
};

#define COPLAN_FILL(T, n) f(s.n);
#define COPLAN_MAKE(Type)                       \
  inline wire::Type Make##Type(uint64_t seed) { \
    wire::Type s;                               \
    Filler f(seed);                             \
    COPLAN_FIELDS_##Type(COPLAN_FILL) return s; \
  }
COPLAN_ALL_TYPES(COPLAN_MAKE)
#undef COPLAN_MAKE
#undef COPLAN_FILL

template <class T>
T MakeSample(uint64_t seed);
#define COPLAN_MAKE_T(Type)                                 \
  template <>                                               \
  inline wire::Type MakeSample<wire::Type>(uint64_t seed) { \
    return Make##Type(seed);                                \
  }
COPLAN_ALL_TYPES(COPLAN_MAKE_T)
#undef COPLAN_MAKE_T

// The key field of keyed types (all are keyed).
inline void SetKey(wire::Measurement& s, int k) { s.agent_id = k; }
inline void SetKey(wire::AgentStatus& s, int k) { s.agent_id = k; }
inline void SetKey(wire::CenterEstimate& s, int k) { s.formation_id = k; }
inline void SetKey(wire::Parameters& s, int k) { s.formation_id = k; }
inline void SetKey(wire::MapProbe& s, int k) { s.formation_id = k; }
inline void SetKey(wire::FieldMap& s, int k) { s.map_id = k; }
inline void SetKey(wire::Waypoint& s, int k) { s.agent_id = k; }
inline void SetKey(wire::ConsensusMsg& s, int k) { s.agent_id = k; }
inline void SetKey(wire::SensorReading& s, int k) { s.agent_id = k; }
inline void SetKey(wire::Pose& s, int k) { s.agent_id = k; }
inline void SetKey(wire::MotionGoal& s, int k) { s.agent_id = k; }
inline void SetKey(wire::ReplicaDigest& s, int k) { s.agent_id = k; }
inline void SetKey(wire::ReplicaHistory& s, int k) { s.for_agent = k; }

}  // namespace coplan::testing
