// The Foxglove WebSocket protocol (foxglove.websocket.v1) as coplan-foxglove speaks it: the
// server's messages, built, and the client's, parsed and checked. Sockets are elsewhere
// (foxglove_server.hpp); this part is fuzzed (tests/fuzz/fuzz_ws_protocol.cpp).
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "coplan/foxglove_view.hpp"

namespace coplan {

constexpr const char* kFoxgloveSubprotocol = "foxglove.websocket.v1";

// What a client asked, or why it cannot be done.
struct ClientRequest {
  enum Kind { kSubscribe, kUnsubscribe, kIgnored, kError } kind = kError;
  std::vector<std::pair<uint32_t, uint32_t>> subscribe;  // (subscription id, channel id)
  std::vector<uint32_t> unsubscribe;                     // subscription ids
  std::string error;                                     // kError: what is wrong, for a status message
};

// A text frame from a client. Subscribe and unsubscribe are served; the operations of
// capabilities this server does not announce (publish, parameters, services, assets, graph)
// are refused with an error naming the operation; anything not a protocol message is an error.
ClientRequest ParseClientText(const std::string& text, size_t channel_count);
// A binary frame from a client: always refused (no clientPublish, no services).
ClientRequest ParseClientBinary(const std::string& data);

std::string ServerInfo(const std::string& name, const std::string& session_id);
std::string Advertise(const std::vector<ChannelSpec>& channels);
// level: 0 info, 1 warning, 2 error.
std::string Status(int level, const std::string& message);
// A binary MESSAGE_DATA frame (opcode 1, subscription id, log time, payload).
std::string MessageData(uint32_t subscription, uint64_t log_time_ns, const std::string& payload);

}  // namespace coplan
