// A learning Ethernet switch with per-port impairment (fixed delay and Bernoulli loss in each
// direction): the kernel bridge plus `tc netem` of a multi-host rehearsal, in user space, for
// kernels built without sch_netem. Pure: frames in, frames out, the clock and the random
// stream supplied by the caller, so its behaviour is deterministic for a seed.
#pragma once
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <random>
#include <vector>

namespace coplan::netsim {

using Frame = std::vector<uint8_t>;

// Impairment of one port's link, in each direction: "in" = frames the host sends (into the
// switch), "out" = frames the switch delivers to the host.
struct Impairment {
  double delay_in_s = 0, delay_out_s = 0;
  double loss_in = 0, loss_out = 0;  // probability in [0, 1)
};

struct PortStats {
  uint64_t rx_frames = 0;   // frames the host sent
  uint64_t rx_dropped = 0;  // of those, dropped on the way in
  uint64_t tx_frames = 0;   // frames delivered to the host
  uint64_t tx_dropped = 0;  // frames for the host dropped on the way out
};

// Completes the UDP or TCP checksum of an IPv4 frame whose sender left it to offload (a veth
// with tx checksum offload hands raw sockets such frames; forwarded as they are, the receiver
// counts them as InCsumErrors and drops them). Returns false, frame unchanged, for anything
// else (not IPv4, a fragment after the first, another protocol, truncated).
bool CompleteL4Checksum(Frame& frame);

class Switch {
 public:
  // Throws std::invalid_argument on a loss outside [0, 1) or a negative delay.
  Switch(std::vector<Impairment> ports, uint64_t seed);

  // A frame the host on `port` sent at time now_s. Too short to carry two MAC addresses: ignored.
  void Receive(int port, const Frame& frame, double now_s);
  // Delivers every frame due by now_s: send(port, frame), in release order per port.
  void Deliver(double now_s, const std::function<void(int, const Frame&)>& send);
  // Time of the next frame due (infinity if none).
  double NextDue() const;

  const std::vector<PortStats>& Stats() const { return stats_; }
  int Ports() const { return static_cast<int>(ports_.size()); }

 private:
  struct Pending {
    double due_s;
    int port;  // destination
    Frame frame;
  };
  bool Lose(double p);
  void Enqueue(int dst, const Frame& f, double ingress_due_s);

  std::vector<Impairment> ports_;
  std::vector<PortStats> stats_;
  std::map<uint64_t, int> mac_port_;  // learned source MAC -> port
  std::deque<Pending> in_flight_;     // kept sorted by due time
  std::mt19937_64 rng_;
};

}  // namespace coplan::netsim
