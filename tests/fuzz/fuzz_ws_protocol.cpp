// Fuzz target: the Foxglove WebSocket protocol as coplan-foxglove parses a client's messages
// (viewer/node/ws_protocol.hpp). The first byte picks a text or a binary frame, the rest is the
// frame. Documented failure: an error request with a reason (sent back as a status message).
// Invariants: nothing throws; a subscription names a channel that exists; an error says why.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ws_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace coplan;
  if (size < 1) return 0;
  const std::string frame(reinterpret_cast<const char*>(data + 1), size - 1);
  constexpr size_t kChannels = 18;  // as many as MissionView advertises
  const ClientRequest r = data[0] % 2 ? ParseClientBinary(frame) : ParseClientText(frame, kChannels);
  if (r.kind == ClientRequest::kError && r.error.empty()) {
    std::fprintf(stderr, "an error without a reason\n");
    std::abort();
  }
  for (const auto& [id, channel] : r.subscribe)
    if (channel >= kChannels) {
      std::fprintf(stderr, "subscription %u to channel %u of %zu\n", id, channel, kChannels);
      std::abort();
    }
  // The reply to an error is valid JSON text (a status message).
  if (r.kind == ClientRequest::kError) (void)Status(2, r.error);
  return 0;
}
