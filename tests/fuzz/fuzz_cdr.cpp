// Fuzz target: the CDR codec of recordings and the Foxglove pass-through (cdr_codec.hpp), as
// coplan-topic play reads a recording. The first byte picks the topic, the rest is the message.
// Documented failure: FromCdr returns why. Invariants: what decodes encodes to bytes that decode
// to the same sample (re-encoding is stable).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "coplan/cdr_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace coplan;
  if (size < 1) return 0;
  const auto kind = static_cast<wire::TopicKind>(data[0] % wire::kTopicKinds);
  return wire::VisitKind(kind, [&](auto tag) {
    using T = decltype(tag);
    T s;
    if (!FromCdr(kind, data + 1, size - 1, &s).empty()) return 0;
    const std::vector<uint8_t> once = ToCdr(s);
    T back;
    const std::string why = FromCdr(once, &back);
    if (!why.empty() || ToCdr(back) != once) {
      std::fprintf(stderr, "re-encoding is not stable: %s\n", why.c_str());
      std::abort();
    }
    return 0;
  });
}
