// coplan-netsim: the switch of a multi-host rehearsal with impaired links. Binds a raw packet
// socket to each named port (the switch ends of veth pairs, in the switch's own network
// namespace), forwards Ethernet frames between them like a learning bridge, and applies a fixed
// delay and a Bernoulli loss to the ports given --impair. Runs until SIGINT/SIGTERM, then writes
// the per-port frame and drop counts as JSON.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <arpa/inet.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <nlohmann/json.hpp>
#include <sys/socket.h>

#include "coplan/netsim_core.hpp"
#include "coplan/process.hpp"

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

struct Args {
  std::vector<std::string> ports, impair;
  uint64_t seed = 1;
  std::string stats, ready;
};

// "NAME=DELAY_MS/LOSS": both directions of that port's link.
void ParseImpair(const std::string& s, const std::vector<std::string>& ports,
                 std::vector<coplan::netsim::Impairment>* out) {
  const size_t eq = s.find('='), slash = s.find('/');
  if (eq == std::string::npos || slash == std::string::npos || slash < eq)
    throw coplan::InputError("--impair " + s + ": expected NAME=DELAY_MS/LOSS, e.g. p3=10/0.05");
  const std::string name = s.substr(0, eq);
  size_t i = 0;
  while (i < ports.size() && ports[i] != name) ++i;
  if (i == ports.size()) throw coplan::InputError("--impair " + s + ": '" + name + "' is not one of the --port names");
  double delay_ms, loss;
  try {
    size_t n1, n2;
    delay_ms = std::stod(s.substr(eq + 1, slash - eq - 1), &n1);
    loss = std::stod(s.substr(slash + 1), &n2);
    if (n1 != slash - eq - 1 || n2 != s.size() - slash - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw coplan::InputError("--impair " + s + ": DELAY_MS and LOSS must be numbers");
  }
  if (!(delay_ms >= 0 && delay_ms <= 10000))
    throw coplan::InputError("--impair " + s + ": DELAY_MS must be in [0, 10000]");
  if (!(loss >= 0 && loss < 1)) throw coplan::InputError("--impair " + s + ": LOSS must be in [0, 1)");
  (*out)[i] = {delay_ms / 1e3, delay_ms / 1e3, loss, loss};
}

int Open(const std::string& name) {
  const unsigned idx = if_nametoindex(name.c_str());
  if (idx == 0) throw coplan::InputError("--port " + name + ": no such interface in this network namespace");
  const int fd = socket(AF_PACKET, SOCK_RAW | SOCK_CLOEXEC, htons(ETH_P_ALL));
  if (fd < 0) throw std::runtime_error("packet socket: " + std::string(std::strerror(errno)) + " (needs CAP_NET_RAW)");
  sockaddr_ll a{};
  a.sll_family = AF_PACKET;
  a.sll_protocol = htons(ETH_P_ALL);
  a.sll_ifindex = static_cast<int>(idx);
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
    throw std::runtime_error("bind to " + name + ": " + std::strerror(errno));
  const int on = 1;  // to learn which frames still need their checksum (TP_STATUS_CSUMNOTREADY)
  if (setsockopt(fd, SOL_PACKET, PACKET_AUXDATA, &on, sizeof on) != 0)
    throw std::runtime_error("PACKET_AUXDATA on " + name + ": " + std::strerror(errno));
  return fd;
}

double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

int Run(const Args& a) {
  if (a.ports.size() < 2) throw coplan::InputError("--port: a switch needs at least two ports");
  std::vector<coplan::netsim::Impairment> imp(a.ports.size());
  for (const auto& s : a.impair) ParseImpair(s, a.ports, &imp);
  coplan::netsim::Switch sw(imp, a.seed);
  std::vector<pollfd> fds;
  for (const auto& p : a.ports) fds.push_back({Open(p), POLLIN, 0});
  signal(SIGINT, OnSignal);
  signal(SIGTERM, OnSignal);
  if (!a.ready.empty()) std::ofstream(a.ready) << "ready\n";
  uint64_t send_errors = 0;
  std::vector<uint8_t> buf(1 << 16);
  auto send = [&](int port, const coplan::netsim::Frame& f) {
    if (::send(fds[port].fd, f.data(), f.size(), 0) < 0) ++send_errors;
  };
  while (!g_stop) {
    const double wait = sw.NextDue() - Now();
    const int timeout_ms = std::isinf(wait) ? 100 : std::max(0, static_cast<int>(std::ceil(wait * 1e3)));
    const int r = poll(fds.data(), fds.size(), std::min(timeout_ms, 100));
    if (r < 0 && errno != EINTR) throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
    for (size_t p = 0; r > 0 && p < fds.size(); ++p) {
      if (!(fds[p].revents & POLLIN)) continue;
      for (;;) {  // drain this port
        sockaddr_ll from{};
        alignas(cmsghdr) char control[CMSG_SPACE(sizeof(tpacket_auxdata))];
        iovec iov{buf.data(), buf.size()};
        msghdr m{};
        m.msg_name = &from;
        m.msg_namelen = sizeof from;
        m.msg_iov = &iov;
        m.msg_iovlen = 1;
        m.msg_control = control;
        m.msg_controllen = sizeof control;
        const ssize_t n = recvmsg(fds[p].fd, &m, MSG_DONTWAIT);
        if (n < 0) break;
        if (from.sll_pkttype == PACKET_OUTGOING) continue;  // our own transmissions on this port
        bool partial = false;
        for (cmsghdr* c = CMSG_FIRSTHDR(&m); c; c = CMSG_NXTHDR(&m, c))
          if (c->cmsg_level == SOL_PACKET && c->cmsg_type == PACKET_AUXDATA)
            partial = (reinterpret_cast<const tpacket_auxdata*>(CMSG_DATA(c))->tp_status & TP_STATUS_CSUMNOTREADY) != 0;
        coplan::netsim::Frame frame(buf.begin(), buf.begin() + n);
        if (partial) coplan::netsim::CompleteL4Checksum(frame);
        sw.Receive(static_cast<int>(p), frame, Now());
      }
    }
    sw.Deliver(Now(), send);
  }
  std::ostream* os = &std::cout;
  std::ofstream f;
  if (!a.stats.empty()) {
    f.open(a.stats);
    if (!f) throw std::runtime_error("cannot write " + a.stats);
    os = &f;
  }
  nlohmann::ordered_json j = {{"send_errors", send_errors}, {"ports", nlohmann::ordered_json::object()}};
  for (size_t p = 0; p < a.ports.size(); ++p) {
    const auto& s = sw.Stats()[p];
    j["ports"][a.ports[p]] = {{"rx_frames", s.rx_frames},
                              {"rx_dropped", s.rx_dropped},
                              {"tx_frames", s.tx_frames},
                              {"tx_dropped", s.tx_dropped}};
  }
  *os << j.dump() << "\n";
  for (auto& p : fds) close(p.fd);
  return coplan::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"User-space Ethernet switch with per-port delay and loss, for multi-host rehearsals", "coplan-netsim"};
  Args a;
  app.add_option("--port", a.ports, "interface to switch (repeatable, at least two)")->required();
  app.add_option("--impair", a.impair,
                 "NAME=DELAY_MS/LOSS: delay and loss on both directions of that port's link (repeatable)");
  app.add_option("--seed", a.seed, "seed of the loss draws")->capture_default_str();
  app.add_option("--stats", a.stats, "write the per-port counts (JSON) here on exit; default stdout");
  app.add_option("--ready-file", a.ready, "written once every port is bound");
  return coplan::RunMain(app, argc, argv, [&] { return Run(a); });
}
