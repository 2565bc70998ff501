#include "coplan/json_codec.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <type_traits>

#include <nlohmann/json.hpp>

namespace coplan {
namespace {

using nlohmann::json;

[[noreturn]] void Bad(const std::string& key, const std::string& why) { throw JsonError("key '" + key + "': " + why); }

template <class T>
void Read(const json& j, const std::string& key, T& out) {
  if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) Bad(key, "expected true or false");
    out = j.get<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    if (!j.is_number_integer()) Bad(key, "expected an integer");
    if (j.is_number_unsigned()) {
      const auto v = j.get<uint64_t>();
      if (v > static_cast<uint64_t>(std::numeric_limits<T>::max())) Bad(key, "integer out of range");
      out = static_cast<T>(v);
    } else {
      const auto v = j.get<int64_t>();
      if (v < static_cast<int64_t>(std::numeric_limits<T>::min()) ||
          (v > 0 && static_cast<uint64_t>(v) > static_cast<uint64_t>(std::numeric_limits<T>::max())))
        Bad(key, "integer out of range");
      out = static_cast<T>(v);
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    // Non-finite values travel as the strings of Protobuf's JSON mapping (what Write prints):
    // an invalid reading's NaN value must survive coplan-topic echo | coplan-topic pub.
    if (j.is_string()) {
      const std::string t = j.get<std::string>();
      if (t == "NaN") out = std::numeric_limits<T>::quiet_NaN();
      else if (t == "Infinity") out = std::numeric_limits<T>::infinity();
      else if (t == "-Infinity") out = -std::numeric_limits<T>::infinity();
      else Bad(key, "expected a number, or \"NaN\", \"Infinity\" or \"-Infinity\"");
      return;
    }
    if (!j.is_number()) Bad(key, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(static_cast<T>(v)))
      Bad(key, "out of this field's range (non-finite values are written \"NaN\", \"Infinity\", \"-Infinity\")");
    out = static_cast<T>(v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!j.is_string()) Bad(key, "expected a string");
    out = j.get<std::string>();
  } else {
    Bad(key, "unsupported");
  }
}

template <class T, size_t N>
void Read(const json& j, const std::string& key, std::array<T, N>& out) {
  if (!j.is_array() || j.size() != N) Bad(key, "expected an array of " + std::to_string(N) + " numbers");
  for (size_t i = 0; i < N; ++i) Read(j[i], key + "[" + std::to_string(i) + "]", out[i]);
}

template <class T>
void Read(const json& j, const std::string& key, std::vector<T>& out) {
  if (!j.is_array()) Bad(key, "expected an array");
  out.resize(j.size());
  for (size_t i = 0; i < j.size(); ++i) Read(j[i], key + "[" + std::to_string(i) + "]", out[i]);
}

template <class T>
json Write(const T& v) {
  if constexpr (std::is_same_v<T, uint8_t>) {
    return static_cast<unsigned>(v);
  } else if constexpr (std::is_floating_point_v<T>) {
    if (std::isnan(v)) return "NaN";
    if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
    return v;
  } else {
    return v;
  }
}
template <class T, size_t N>
json Write(const std::array<T, N>& a) {
  json j = json::array();
  for (const T& x : a) j.push_back(Write(x));
  return j;
}
template <class T>
json Write(const std::vector<T>& a) {
  json j = json::array();
  for (const T& x : a) j.push_back(Write(x));
  return j;
}

#define COPLAN_JSON_OUT(T, n) j[#n] = Write(s.n);
#define COPLAN_JSON_KEY(T, n) #n,
#define COPLAN_JSON_IN(T, n) \
  if (j.contains(#n)) Read(j.at(#n), #n, s.n);
#define COPLAN_CODEC(Type)                                                             \
  std::string Out(const wire::Type& s) {                                               \
    json j = json::object();                                                           \
    COPLAN_FIELDS_##Type(COPLAN_JSON_OUT) return j.dump();                             \
  }                                                                                    \
  void In(const json& j, wire::Type& s) {                                              \
    static const std::set<std::string> keys = {COPLAN_FIELDS_##Type(COPLAN_JSON_KEY)}; \
    for (auto it = j.begin(); it != j.end(); ++it)                                     \
      if (!keys.count(it.key())) Bad(it.key(), "unknown key for " #Type);              \
    s = wire::Type{};                                                                  \
    COPLAN_FIELDS_##Type(COPLAN_JSON_IN)                                               \
  }
COPLAN_ALL_TYPES(COPLAN_CODEC)
#undef COPLAN_CODEC

}  // namespace

std::string ToJson(wire::TopicKind k, const void* p) {
  return wire::VisitKind(k, [&](auto tag) { return Out(*static_cast<const decltype(tag)*>(p)); });
}

void FromJson(wire::TopicKind k, const std::string& text, void* out) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number like 1e999
    throw JsonError(std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object()) throw JsonError("expected a JSON object");
  wire::VisitKind(k, [&](auto tag) { In(j, *static_cast<decltype(tag)*>(out)); });
}

}  // namespace coplan
