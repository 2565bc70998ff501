#define ASIO_STANDALONE
#define _WEBSOCKETPP_CPP11_STL_
#include "foxglove_server.hpp"

#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include "ws_protocol.hpp"

namespace coplan {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;

struct FoxgloveServer::Impl {
  FoxgloveServerOptions o;
  std::vector<ChannelSpec> channels;
  WsServer ws;
  std::thread io;
  struct Client {
    std::map<uint32_t, uint32_t> subs;  // subscription id -> channel
    std::string peer;
  };
  std::map<Hdl, Client, std::owner_less<Hdl>> clients;  // I/O thread only
  std::vector<std::string> latest;                      // by channel, I/O thread only
  std::vector<int64_t> latest_time;
  mutable std::mutex stats_m;
  FoxgloveServerStats stats;
  uint16_t port = 0;

  void Count(long long FoxgloveServerStats::*field, long long n = 1) {
    std::lock_guard<std::mutex> g(stats_m);
    stats.*field += n;
  }
  // Sends to one client unless its queue is past the limit: then it is dropped.
  bool Send(Hdl h, const std::string& data, websocketpp::frame::opcode::value op) {
    std::error_code ec;
    WsServer::connection_ptr con = ws.get_con_from_hdl(h, ec);
    if (ec || con->get_state() != websocketpp::session::state::open) return false;
    if (con->get_buffered_amount() + data.size() > o.max_client_buffer) {
      Drop(h, con, "it stopped reading: " + std::to_string(con->get_buffered_amount()) + " bytes unsent");
      return false;
    }
    ws.send(h, data, op, ec);
    if (!ec && op == websocketpp::frame::opcode::binary) Count(&FoxgloveServerStats::sent);
    return !ec;
  }
  void Drop(Hdl h, const WsServer::connection_ptr& con, const std::string& why) {
    const auto it = clients.find(h);
    std::cerr << o.name << ": dropped client " << (it != clients.end() ? it->second.peer : "?") << ": " << why << "\n";
    clients.erase(h);
    Count(&FoxgloveServerStats::dropped_clients);
    std::error_code ec;
    con->terminate(ec);  // no close handshake: its socket is what is full
  }
  void Deliver(const ViewMessage& m) {
    const size_t c = static_cast<size_t>(m.channel);
    if (c >= channels.size()) return;
    latest[c] = m.payload;
    latest_time[c] = m.log_time_ns;
    std::vector<std::pair<Hdl, uint32_t>> to;
    for (auto& [h, cl] : clients)
      for (auto& [sub, ch] : cl.subs)
        if (ch == c) to.emplace_back(h, sub);
    for (auto& [h, sub] : to)
      Send(h, MessageData(sub, static_cast<uint64_t>(m.log_time_ns), m.payload), websocketpp::frame::opcode::binary);
  }
  void OnMessage(Hdl h, WsServer::message_ptr msg) {
    const auto it = clients.find(h);
    if (it == clients.end()) return;
    const bool text = msg->get_opcode() == websocketpp::frame::opcode::text;
    const ClientRequest r =
        text ? ParseClientText(msg->get_payload(), channels.size()) : ParseClientBinary(msg->get_payload());
    if (r.kind == ClientRequest::kError) {
      Count(&FoxgloveServerStats::malformed);
      Send(h, Status(2, r.error), websocketpp::frame::opcode::text);
      return;
    }
    for (uint32_t id : r.unsubscribe) it->second.subs.erase(id);
    for (auto& [id, ch] : r.subscribe) {
      const auto c = clients.find(h);  // a send below may have dropped the client
      if (c == clients.end()) return;
      c->second.subs[id] = ch;
      if (!latest[ch].empty())
        Send(h, MessageData(id, static_cast<uint64_t>(latest_time[ch]), latest[ch]),
             websocketpp::frame::opcode::binary);
    }
  }
  bool Validate(Hdl h) {
    WsServer::connection_ptr con = ws.get_con_from_hdl(h);
    for (const std::string& p : con->get_requested_subprotocols())
      if (p == kFoxgloveSubprotocol) {
        con->select_subprotocol(p);
        return true;
      }
    con->set_status(websocketpp::http::status_code::bad_request,
                    std::string("subprotocol ") + kFoxgloveSubprotocol + " required");
    return false;
  }
  void OnOpen(Hdl h) {
    WsServer::connection_ptr con = ws.get_con_from_hdl(h);
    clients[h].peer = con->get_remote_endpoint();
    Count(&FoxgloveServerStats::clients);
    Send(h, ServerInfo(o.name, std::to_string(port)), websocketpp::frame::opcode::text);
    Send(h, Advertise(channels), websocketpp::frame::opcode::text);
  }
  void OnHttp(Hdl h) {
    WsServer::connection_ptr con = ws.get_con_from_hdl(h);
    const std::string& uri = con->get_resource();
    if (uri == "/" || uri == "/index.html") {
      con->set_status(websocketpp::http::status_code::ok);
      con->append_header("Content-Type", "text/html; charset=utf-8");
      con->append_header("Cache-Control", "no-store");
      con->set_body(o.page);
    } else {
      con->set_status(websocketpp::http::status_code::not_found);
      con->set_body("not found\n");
    }
  }
};

FoxgloveServer::FoxgloveServer(const FoxgloveServerOptions& o, const std::vector<ChannelSpec>& channels)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.o = o;
  s.channels = channels;
  s.latest.assign(channels.size(), "");
  s.latest_time.assign(channels.size(), 0);
  s.ws.clear_access_channels(websocketpp::log::alevel::all);
  s.ws.clear_error_channels(websocketpp::log::elevel::all);
  s.ws.init_asio();
  s.ws.set_reuse_addr(true);
  s.ws.set_max_message_size(o.max_client_message);
  s.ws.set_validate_handler([&s](Hdl h) { return s.Validate(h); });
  s.ws.set_open_handler([&s](Hdl h) { s.OnOpen(h); });
  s.ws.set_close_handler([&s](Hdl h) { s.clients.erase(h); });
  s.ws.set_fail_handler([&s](Hdl h) { s.clients.erase(h); });
  s.ws.set_message_handler([&s](Hdl h, WsServer::message_ptr m) {
    try {  // whatever a client sends, the server goes on (the parser is fuzzed; this is the backstop)
      s.OnMessage(h, m);
    } catch (const std::exception& e) {
      s.Count(&FoxgloveServerStats::malformed);
      std::cerr << s.o.name << ": a client message could not be handled: " << e.what() << "\n";
    }
  });
  s.ws.set_http_handler([&s](Hdl h) { s.OnHttp(h); });
  std::error_code ec;
  const auto addr = asio::ip::make_address(o.bind, ec);
  if (ec) throw std::runtime_error("--bind " + o.bind + ": not an IP address (" + ec.message() + ")");
  s.ws.listen(asio::ip::tcp::endpoint(addr, o.port), ec);
  if (ec)
    throw std::runtime_error("cannot listen on " + o.bind + ":" + std::to_string(o.port) + " (" + ec.message() + ")");
  s.ws.start_accept(ec);
  if (ec)
    throw std::runtime_error("cannot accept on " + o.bind + ":" + std::to_string(o.port) + " (" + ec.message() + ")");
  s.port = s.ws.get_local_endpoint(ec).port();
  s.io = std::thread([&s] { s.ws.run(); });
}

FoxgloveServer::~FoxgloveServer() {
  Impl& s = *impl_;
  asio::post(s.ws.get_io_service(), [&s] {
    std::error_code ec;
    s.ws.stop_listening(ec);
    for (auto& [h, cl] : s.clients) s.ws.close(h, websocketpp::close::status::going_away, "mission over", ec);
  });
  // What was published before is sent first (the I/O thread's queue is in order); the close
  // handshakes get up to 5 s, then the loop stops whatever is left.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < end && !s.ws.stopped())
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  s.ws.stop();
  if (s.io.joinable()) s.io.join();
}

uint16_t FoxgloveServer::port() const { return impl_->port; }

void FoxgloveServer::Publish(const ViewMessage& m) {
  Impl* s = impl_.get();
  asio::post(s->ws.get_io_service(), [s, m] { s->Deliver(m); });
}

void FoxgloveServer::Publish(std::vector<ViewMessage> batch) {
  if (batch.empty()) return;
  Impl* s = impl_.get();
  asio::post(s->ws.get_io_service(), [s, b = std::move(batch)] {
    for (const ViewMessage& m : b) s->Deliver(m);
  });
}

FoxgloveServerStats FoxgloveServer::stats() const {
  std::lock_guard<std::mutex> g(impl_->stats_m);
  return impl_->stats;
}

}  // namespace coplan
