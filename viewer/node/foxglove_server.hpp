// The WebSocket side of coplan-foxglove (websocketpp over standalone Asio, one I/O thread):
// the Foxglove protocol on every connection, and the page at "/" over plain HTTP on the same
// port. Publish never blocks its caller: messages are handed to the I/O thread, and a client
// whose unsent data pass the limit (it stopped reading, or reads slower than the mission
// writes) is dropped, counted and logged.
#pragma once
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "coplan/foxglove_view.hpp"

namespace coplan {

struct FoxgloveServerOptions {
  std::string bind = "127.0.0.1";         // loopback unless told otherwise
  uint16_t port = 8765;                   // 0: any free port (port() tells which)
  size_t max_client_buffer = 32u << 20;   // bytes queued for one client before it is dropped
  size_t max_client_message = 64u << 10;  // a client's message beyond this closes its connection
  std::string page;                       // served at "/" (HTML)
  std::string name = "coplan-foxglove";
};

struct FoxgloveServerStats {
  long long clients = 0, dropped_clients = 0, sent = 0, malformed = 0;
};

class FoxgloveServer {
 public:
  // Listens at once; throws std::runtime_error naming the address when it cannot.
  FoxgloveServer(const FoxgloveServerOptions& o, const std::vector<ChannelSpec>& channels);
  ~FoxgloveServer();  // closes every connection and joins the I/O thread
  uint16_t port() const;
  // Any thread; returns at once. A subscriber gets every later message of the channel; a new
  // subscriber gets the channel's latest message at once (the latest map when it connects).
  void Publish(const ViewMessage& m);
  // The same for several, in order, handed to the I/O thread at once (it wakes once).
  void Publish(std::vector<ViewMessage> batch);
  FoxgloveServerStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coplan
