// The project's CDR codec (cdr_codec.hpp, what recordings and the Foxglove pass-through carry)
// gives the same bytes as Fast DDS's generated serializer, for every wire type: any CDR reader
// with the IDL reads a recording as a DDS reader would have read the samples.
#include <cstring>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include "coplan/cdr_codec.hpp"
#include "coplan/fast_convert.hpp"
#include "coplan/json_codec.hpp"

#include "coplanPubSubTypes.h"
#include "dds_test_util.hpp"

namespace coplan {
namespace {

#define COPLAN_CDR_VENDOR_TEST(Type)                                                                \
  TEST(CdrCodec, Type##EqualsFastDdsBytes) {                                                        \
    for (uint64_t seed = 1; seed <= 16; ++seed) {                                                   \
      const wire::Type src = testing::MakeSample<wire::Type>(seed);                                 \
      coplan::msg::Type dst;                                                                        \
      fast::ToVendor(src, dst);                                                                     \
      coplan::msg::Type##PubSubType ts;                                                             \
      eprosima::fastrtps::rtps::SerializedPayload_t payload(ts.getSerializedSizeProvider (&dst)()); \
      ASSERT_TRUE(ts.serialize(&dst, &payload));                                                    \
      const std::vector<uint8_t> ours = ToCdr(src);                                                 \
      ASSERT_GE(payload.length, ours.size()) << ToJson(src);                                        \
      EXPECT_EQ(std::memcmp(payload.data, ours.data(), 2), 0) << "encapsulation";                   \
      EXPECT_EQ(std::vector<uint8_t>(payload.data + 4, payload.data + ours.size()),                 \
                std::vector<uint8_t>(ours.begin() + 4, ours.end()))                                 \
          << ToJson(src);                                                                           \
      EXPECT_LE(payload.length - ours.size(), 3u) << "only padding may follow";                     \
      wire::Type back;                                                                              \
      EXPECT_EQ(FromCdr(wire::Traits<wire::Type>::kind, payload.data, payload.length, &back), "");  \
      EXPECT_EQ(ToCdr(back), ours);                                                                 \
    }                                                                                               \
  }
COPLAN_ALL_TYPES(COPLAN_CDR_VENDOR_TEST)
#undef COPLAN_CDR_VENDOR_TEST

}  // namespace
}  // namespace coplan
