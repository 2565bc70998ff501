#include "ws_protocol.hpp"

#include <nlohmann/json.hpp>

namespace coplan {
namespace {

using nlohmann::json;

ClientRequest Error(std::string why) {
  ClientRequest r;
  r.kind = ClientRequest::kError;
  r.error = std::move(why);
  return r;
}

bool AsId(const json& j, uint32_t* out) {
  if (!j.is_number_unsigned() && !(j.is_number_integer() && j.get<int64_t>() >= 0)) return false;
  const uint64_t v = j.get<uint64_t>();
  if (v > 0xffffffffu) return false;
  *out = static_cast<uint32_t>(v);
  return true;
}

void PutLe(std::string* s, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) s->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

ClientRequest Subscribe(const json& j, size_t channel_count) {
  const auto it = j.find("subscriptions");
  if (it == j.end() || !it->is_array()) return Error("subscribe: 'subscriptions' must be an array");
  ClientRequest r;
  r.kind = ClientRequest::kSubscribe;
  for (const json& s : *it) {
    uint32_t id, channel;
    if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !AsId(s["id"], &id) ||
        !AsId(s["channelId"], &channel))
      return Error("subscribe: each subscription needs an unsigned 32-bit 'id' and 'channelId'");
    if (channel >= channel_count) return Error("subscribe: no channel " + std::to_string(channel));
    r.subscribe.emplace_back(id, channel);
  }
  return r;
}

ClientRequest Unsubscribe(const json& j) {
  const auto it = j.find("subscriptionIds");
  if (it == j.end() || !it->is_array()) return Error("unsubscribe: 'subscriptionIds' must be an array");
  ClientRequest r;
  r.kind = ClientRequest::kUnsubscribe;
  for (const json& s : *it) {
    uint32_t id;
    if (!AsId(s, &id)) return Error("unsubscribe: subscription ids are unsigned 32-bit integers");
    r.unsubscribe.push_back(id);
  }
  return r;
}

}  // namespace

ClientRequest ParseClientText(const std::string& text, size_t channel_count) {
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return Error("not JSON");
  if (!j.is_object()) return Error("not a JSON object");
  const auto op = j.find("op");
  if (op == j.end() || !op->is_string()) return Error("no 'op' string");
  const std::string name = op->get<std::string>();
  if (name == "subscribe") return Subscribe(j, channel_count);
  if (name == "unsubscribe") return Unsubscribe(j);
  static const char* kUnannounced[] = {"advertise",
                                       "unadvertise",
                                       "getParameters",
                                       "setParameters",
                                       "subscribeParameterUpdates",
                                       "unsubscribeParameterUpdates",
                                       "subscribeConnectionGraph",
                                       "unsubscribeConnectionGraph",
                                       "fetchAsset"};
  for (const char* u : kUnannounced)
    if (name == u) return Error("'" + name + "' is not supported by this server (a read-only view of the mission)");
  return Error("unknown op '" + name.substr(0, 64) + "'");
}

ClientRequest ParseClientBinary(const std::string& data) {
  if (data.empty()) return Error("an empty binary message");
  return Error("binary op " + std::to_string(static_cast<uint8_t>(data[0])) +
               " is not supported by this server (no clientPublish, no services)");
}

std::string ServerInfo(const std::string& name, const std::string& session_id) {
  return json{{"op", "serverInfo"},
              {"name", name},
              {"capabilities", json::array()},
              {"supportedEncodings", json::array()},
              {"metadata", json::object()},
              {"sessionId", session_id}}
      .dump();
}

std::string Advertise(const std::vector<ChannelSpec>& channels) {
  json list = json::array();
  for (size_t i = 0; i < channels.size(); ++i) {
    const ChannelSpec& c = channels[i];
    list.push_back({{"id", i},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  }
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string Status(int level, const std::string& message) {
  // The message may quote a client's bytes (an op's name, cut at 64 bytes, perhaps inside a UTF-8
  // sequence): invalid UTF-8 is replaced (U+FFFD), never thrown (the fuzzer's regress_ input).
  return json{{"op", "status"}, {"level", level}, {"message", message}}.dump(-1, ' ', false,
                                                                             json::error_handler_t::replace);
}

std::string MessageData(uint32_t subscription, uint64_t log_time_ns, const std::string& payload) {
  std::string s;
  s.reserve(13 + payload.size());
  s.push_back(1);
  PutLe(&s, subscription, 4);
  PutLe(&s, log_time_ns, 8);
  s += payload;
  return s;
}

}  // namespace coplan
