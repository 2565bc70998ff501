#include "coplan/netsim_core.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace coplan::netsim {
namespace {

uint64_t Mac(const Frame& f, size_t offset) {
  uint64_t m = 0;
  for (size_t i = 0; i < 6; ++i) m = (m << 8) | f[offset + i];
  return m;
}
bool IsGroup(uint64_t mac) { return (mac >> 40) & 1; }  // broadcast or multicast: I/G bit

uint32_t Sum16(const uint8_t* p, size_t n, uint32_t acc) {
  for (size_t i = 0; i + 1 < n; i += 2) acc += (uint32_t(p[i]) << 8) | p[i + 1];
  if (n & 1) acc += uint32_t(p[n - 1]) << 8;
  return acc;
}

}  // namespace

bool CompleteL4Checksum(Frame& f) {
  constexpr size_t kEth = 14;
  if (f.size() < kEth + 20 || f[12] != 0x08 || f[13] != 0x00) return false;  // IPv4 only
  const uint8_t* ip = f.data() + kEth;
  const size_t ihl = size_t(ip[0] & 0x0f) * 4;
  const size_t total = (size_t(ip[2]) << 8) | ip[3];
  const uint8_t proto = ip[9];
  const bool later_fragment = ((ip[6] & 0x1f) | ip[7]) != 0;
  if ((ip[0] >> 4) != 4 || ihl < 20 || total < ihl || kEth + total > f.size() || later_fragment) return false;
  if ((ip[6] & 0x20) != 0) return false;  // first of several fragments: checksum covers bytes not here
  size_t at;
  if (proto == 17) at = 6;       // UDP
  else if (proto == 6) at = 16;  // TCP
  else return false;
  const size_t l4 = kEth + ihl, len = total - ihl;
  if (len < at + 2) return false;
  f[l4 + at] = f[l4 + at + 1] = 0;
  uint32_t acc = Sum16(ip + 12, 8, 0) + proto + uint32_t(len);  // pseudo-header
  acc = Sum16(f.data() + l4, len, acc);
  while (acc >> 16) acc = (acc & 0xffff) + (acc >> 16);
  uint16_t c = static_cast<uint16_t>(~acc);
  if (proto == 17 && c == 0) c = 0xffff;  // UDP: 0 means "no checksum"
  f[l4 + at] = uint8_t(c >> 8);
  f[l4 + at + 1] = uint8_t(c & 0xff);
  return true;
}

Switch::Switch(std::vector<Impairment> ports, uint64_t seed)
    : ports_(std::move(ports)), stats_(ports_.size()), rng_(seed) {
  for (size_t i = 0; i < ports_.size(); ++i) {
    const auto& p = ports_[i];
    const std::string where = "port " + std::to_string(i) + ": ";
    if (!(p.loss_in >= 0 && p.loss_in < 1) || !(p.loss_out >= 0 && p.loss_out < 1))
      throw std::invalid_argument(where + "loss must be in [0, 1)");
    if (!(p.delay_in_s >= 0) || !(p.delay_out_s >= 0)) throw std::invalid_argument(where + "delay must be >= 0");
  }
}

bool Switch::Lose(double p) { return p > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < p; }

void Switch::Enqueue(int dst, const Frame& f, double ingress_due_s) {
  if (Lose(ports_[dst].loss_out)) {
    ++stats_[dst].tx_dropped;
    return;
  }
  Pending p{ingress_due_s + ports_[dst].delay_out_s, dst, f};
  // Insert after every frame due no later (stable: FIFO among equal due times).
  auto it = std::upper_bound(in_flight_.begin(), in_flight_.end(), p.due_s,
                             [](double t, const Pending& q) { return t < q.due_s; });
  in_flight_.insert(it, std::move(p));
}

void Switch::Receive(int port, const Frame& frame, double now_s) {
  if (port < 0 || port >= Ports() || frame.size() < 12) return;
  ++stats_[port].rx_frames;
  if (Lose(ports_[port].loss_in)) {
    ++stats_[port].rx_dropped;
    return;
  }
  const uint64_t dst = Mac(frame, 0), src = Mac(frame, 6);
  if (!IsGroup(src)) mac_port_[src] = port;
  const double due = now_s + ports_[port].delay_in_s;
  const auto known = IsGroup(dst) ? mac_port_.end() : mac_port_.find(dst);
  if (known != mac_port_.end()) {
    if (known->second != port) Enqueue(known->second, frame, due);
    return;
  }
  for (int p = 0; p < Ports(); ++p)  // flood
    if (p != port) Enqueue(p, frame, due);
}

void Switch::Deliver(double now_s, const std::function<void(int, const Frame&)>& send) {
  while (!in_flight_.empty() && in_flight_.front().due_s <= now_s) {
    Pending p = std::move(in_flight_.front());
    in_flight_.pop_front();
    ++stats_[p.port].tx_frames;
    send(p.port, p.frame);
  }
}

double Switch::NextDue() const {
  return in_flight_.empty() ? std::numeric_limits<double>::infinity() : in_flight_.front().due_s;
}

}  // namespace coplan::netsim
