// Every wire type, generated from the type list (COPLAN_ALL_TYPES) and each type's field list
// (COPLAN_FIELDS_<Type>): a type added to the IDL mirror is tested here without a new line.
// The JSON codec (coplan-topic, logs) must give back every field bit for bit, for random
// samples and for each numeric type's extremes; topic names must parse back to their kind.
#include <limits>

#include <gtest/gtest.h>

#include "coplan/json_codec.hpp"

#include "../dds/dds_test_util.hpp"

namespace coplan {
namespace {

// The kinds enum and the type list agree (one kind per type, in the list's order).
#define COPLAN_COUNT(Type) +1
static_assert(0 COPLAN_ALL_TYPES(COPLAN_COUNT) == wire::kTopicKinds, "one TopicKind per wire type");
#undef COPLAN_COUNT

// Every field at an extreme of its type: integers at their minimum or maximum, doubles at the
// largest, smallest normal and denormal magnitudes, NaN and both infinities (an invalid
// reading's value is NaN on the wire), strings with quotes, backslashes and
// non-ASCII text, vectors empty or of one element.
class Extremes {
 public:
  explicit Extremes(bool high) : high_(high) {}
  template <class T>
  void operator()(T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      v = high_;
    } else if constexpr (std::is_integral_v<T>) {
      v = high_ ? std::numeric_limits<T>::max() : std::numeric_limits<T>::min();
    } else if constexpr (std::is_floating_point_v<T>) {
      const T pick[] = {std::numeric_limits<T>::max(),
                        -std::numeric_limits<T>::min(),
                        std::numeric_limits<T>::denorm_min(),
                        -std::numeric_limits<T>::lowest(),
                        static_cast<T>(0.1),
                        std::numeric_limits<T>::quiet_NaN(),
                        std::numeric_limits<T>::infinity(),
                        -std::numeric_limits<T>::infinity()};
      v = pick[n_++ % 8];
    }
  }
  template <class T, size_t N>
  void operator()(std::array<T, N>& a) {
    for (auto& x : a) (*this)(x);
  }
  template <class T>
  void operator()(std::vector<T>& v) {
    v.resize(high_ ? 1 : 0);
    for (auto& x : v) (*this)(x);
  }
  void operator()(std::string& s) { s = high_ ? "lap,\"z\\x\"\t,\xc2\xb5g/m\xc2\xb3" : ""; }

 private:
  bool high_;
  int n_ = 0;
};

#define COPLAN_FILL(T, n) f(s.n);
#define COPLAN_EXTREME(Type)                    \
  wire::Type Extreme##Type(bool high) {         \
    wire::Type s;                               \
    Extremes f(high);                           \
    COPLAN_FIELDS_##Type(COPLAN_FILL) return s; \
  }
COPLAN_ALL_TYPES(COPLAN_EXTREME)
#undef COPLAN_EXTREME
#undef COPLAN_FILL

template <class T>
void ExpectJsonRoundTrip(const T& s) {
  const std::string json = ToJson(s);
  T back;
  ASSERT_NO_THROW(back = FromJson<T>(json)) << json;
  // NaN equals nothing: with a NaN in the sample, the printed forms show the NaNs came back.
  if (json.find("\"NaN\"") == std::string::npos) {
    EXPECT_TRUE(back == s) << "sent     " << json << "\nreturned " << ToJson(back);
  }
  EXPECT_EQ(ToJson(back), json);
}

#define COPLAN_ROUND_TRIP_TEST(Type)                                                                        \
  TEST(WireTypes, Type##JsonRoundTripKeepsEveryField) {                                                     \
    for (uint64_t seed = 1; seed <= 64; ++seed) ExpectJsonRoundTrip(testing::MakeSample<wire::Type>(seed)); \
    ExpectJsonRoundTrip(Extreme##Type(true));                                                               \
    ExpectJsonRoundTrip(Extreme##Type(false));                                                              \
    ExpectJsonRoundTrip(wire::Type{});                                                                      \
    wire::TopicKind k;                                                                                      \
    ASSERT_TRUE(wire::ParseTopic(#Type, &k));                                                               \
    EXPECT_EQ(k, wire::Traits<wire::Type>::kind);                                                           \
    ASSERT_TRUE(wire::ParseTopic(wire::TopicName(k), &k));                                                  \
    EXPECT_EQ(k, wire::Traits<wire::Type>::kind);                                                           \
  }
COPLAN_ALL_TYPES(COPLAN_ROUND_TRIP_TEST)
#undef COPLAN_ROUND_TRIP_TEST

// The fillers reach every field: a sample differs from the default in each type (else the
// round trips above would compare zeros).
#define COPLAN_DIFFERS(T, n) EXPECT_FALSE(s.n == d.n) << #n;  // NaN differs too
#define COPLAN_FILLED_TEST(Type)                   \
  TEST(WireTypes, Type##ExtremesSetEveryField) {   \
    const wire::Type s = Extreme##Type(true), d{}; \
    COPLAN_FIELDS_##Type(COPLAN_DIFFERS)           \
  }
COPLAN_ALL_TYPES(COPLAN_FILLED_TEST)
#undef COPLAN_FILLED_TEST
#undef COPLAN_DIFFERS

}  // namespace
}  // namespace coplan
