// Every wire type, generated from the type list (COPLAN_ALL_TYPES) and each type's field list
// (COPLAN_FIELDS_<Type>): a type added to the IDL mirror is tested here without a new line.
// The JSON codec (coplan-topic, logs) must give back every field bit for bit, for random
// samples and for each numeric type's extremes; topic names must parse back to their kind.
#include <limits>

#include <gtest/gtest.h>

#include "coplan/cdr_codec.hpp"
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

// CDR back to the same struct: its re-encoding is the same bytes (NaN payloads included, which
// == cannot compare).
template <class T>
void ExpectCdrRoundTrip(const T& s) {
  const std::vector<uint8_t> cdr = ToCdr(s);
  T back;
  ASSERT_EQ(FromCdr(cdr, &back), "") << ToJson(s);
  EXPECT_EQ(ToCdr(back), cdr) << ToJson(s);
  EXPECT_EQ(ToJson(back), ToJson(s));
}

#define COPLAN_ROUND_TRIP_TEST(Type)                                                                        \
  TEST(WireTypes, Type##JsonRoundTripKeepsEveryField) {                                                     \
    for (uint64_t seed = 1; seed <= 64; ++seed) ExpectJsonRoundTrip(testing::MakeSample<wire::Type>(seed)); \
    ExpectJsonRoundTrip(Extreme##Type(true));                                                               \
    ExpectJsonRoundTrip(Extreme##Type(false));                                                              \
    ExpectJsonRoundTrip(wire::Type{});                                                                      \
    for (uint64_t seed = 1; seed <= 64; ++seed) ExpectCdrRoundTrip(testing::MakeSample<wire::Type>(seed));  \
    ExpectCdrRoundTrip(Extreme##Type(true));                                                                \
    ExpectCdrRoundTrip(Extreme##Type(false));                                                               \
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

// Every truncation of a valid sample is refused with a reason, never read past its end.
TEST(WireTypes, CdrRefusesEveryTruncation) {
  const std::vector<uint8_t> full = ToCdr(testing::MakeSample<wire::FieldMap>(7));
  for (size_t n = 0; n + 4 <= full.size(); ++n) {  // the last 3 bytes may be padding
    std::vector<uint8_t> cut(full.begin(), full.begin() + n);
    wire::FieldMap m;
    EXPECT_NE(FromCdr(cut, &m), "") << "accepted " << n << " of " << full.size() << " bytes";
  }
}

TEST(WireTypes, CdrRefusesLiesWithAReason) {
  wire::Measurement m = testing::MakeSample<wire::Measurement>(3);
  std::vector<uint8_t> b = ToCdr(m);
  wire::Measurement out;
  // valid, a boolean: the byte before 7 bytes of padding and pos_std_m, the last field (a double).
  b[b.size() - 16] = 7;
  EXPECT_NE(FromCdr(b, &out).find("boolean is 7"), std::string::npos) << FromCdr(b, &out);
  b = ToCdr(m);
  b[1] = 9;
  EXPECT_NE(FromCdr(b, &out).find("not classic CDR"), std::string::npos);
  b = ToCdr(m);
  b.insert(b.end(), 8, 0);
  EXPECT_NE(FromCdr(b, &out).find("after the last field"), std::string::npos);
  // A sequence whose count claims more elements than there are bytes: refused before allocating.
  wire::FieldMap f = testing::MakeSample<wire::FieldMap>(5);
  f.units = "ppm";
  f.values.assign(2, 1.f);
  f.std_values.clear();
  b = ToCdr(f);
  const size_t count_at = b.size() - 4 - 2 * 4 - 4;  // values' count, before 2 floats and std's count
  b[count_at + 3] = 0x7f;
  wire::FieldMap fo;
  EXPECT_NE(FromCdr(b, &fo).find("a sequence of"), std::string::npos) << FromCdr(b, &fo);
}

// Big-endian CDR (header 0,0) reads back to the same sample.
TEST(WireTypes, CdrReadsBigEndian) {
  wire::Waypoint w = testing::MakeSample<wire::Waypoint>(11);
  // Waypoint: int32 x4 at 0..15, int64 at 16 (after agent_id, formation_id, step, padding), ...
  // built by hand: every field big endian at its CDR offset.
  std::vector<uint8_t> le = ToCdr(w), be = le;
  be[1] = 0;
  auto swap = [&](size_t at, size_t n) { std::reverse(be.begin() + at, be.begin() + at + n); };
  const size_t h = 4;
  swap(h + 0, 4), swap(h + 4, 4), swap(h + 8, 4), swap(h + 16, 8), swap(h + 24, 8), swap(h + 32, 8), swap(h + 40, 8);
  wire::Waypoint back;
  ASSERT_EQ(FromCdr(be, &back), "");
  EXPECT_EQ(ToCdr(back), le);
}

// The embedded IDL is idl/coplan.idl as it was configured.
TEST(WireTypes, TheEmbeddedIdlDeclaresEveryType) {
#define COPLAN_DECLARED(Type) EXPECT_NE(CoplanIdl().find("struct " #Type " {"), std::string::npos) << #Type;
  COPLAN_ALL_TYPES(COPLAN_DECLARED)
#undef COPLAN_DECLARED
}

}  // namespace
}  // namespace coplan
