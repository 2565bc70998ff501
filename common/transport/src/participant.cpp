#include <iostream>
#include <signal.h>

#include <arpa/inet.h>

#include "coplan/transport.hpp"

namespace coplan {

std::atomic<bool>& StopRequested() {
  static std::atomic<bool> stop{false};  // lock-free: safe to store from a signal handler
  return stop;
}

void InstallStopHandler() {
  static_assert(std::atomic<bool>::is_always_lock_free, "the stop flag is set from a signal handler");
  struct sigaction sa {};
  sa.sa_handler = [](int) { StopRequested().store(true); };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
}

bool ParseVendor(const std::string& s, Vendor* v) {
  if (s == "fast") *v = Vendor::kFast;
  else if (s == "cyclone") *v = Vendor::kCyclone;
  else return false;
  return true;
}

const char* VendorName(Vendor v) { return v == Vendor::kFast ? "fast" : "cyclone"; }

int DiscoveryServerPort(int domain, int server) { return 11811 + 4 * domain + server; }
int CycloneDiscoveryPort(int domain, int index) { return 7400 + 250 * domain + 10 + 2 * index; }

bool TransportOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (domain_id < 0 || domain_id > 232)
    return fail("domain id " + std::to_string(domain_id) + " out of range [0, 232]");
  in_addr a;
  for (const auto& i : interfaces)
    if (inet_pton(AF_INET, i.c_str(), &a) != 1) return fail("interface '" + i + "' is not an IPv4 address");
  for (const auto& p : peers)
    if (inet_pton(AF_INET, p.c_str(), &a) != 1) return fail("peer '" + p + "' is not an IPv4 address");
  if (inet_pton(AF_INET, discovery.server_host.c_str(), &a) != 1)
    return fail("discovery server host '" + discovery.server_host + "' is not an IPv4 address");
  if (discovery.server_id >= kDiscoveryServers)
    return fail("discovery server id " + std::to_string(discovery.server_id) + " out of range [0, " +
                std::to_string(kDiscoveryServers - 1) + "]");
  if (discovery.server_id >= 0 && vendor != Vendor::kFast)
    return fail("a discovery server is a Fast DDS participant (Cyclone DDS has none: its server mode is peer lists)");
  if (discovery.index_limit < 1 || discovery.index_limit > 119)
    return fail("participant index limit " + std::to_string(discovery.index_limit) + " out of range [1, 119]");
  const bool topology = discovery.participant_index >= 0 || !discovery.index_peers.empty();
  if (topology && (vendor != Vendor::kCyclone || discovery.mode != Discovery::kServer))
    return fail("participant indices and index peers are Cyclone DDS's server mode (peer lists)");
  if (discovery.participant_index > 119) return fail("participant index out of range [0, 119]");
  for (const auto& p : discovery.index_peers) {
    if (inet_pton(AF_INET, p.address.c_str(), &a) != 1)
      return fail("index peer '" + p.address + "' is not an IPv4 address");
    if (p.index < 0 || p.index > 119) return fail("index peer " + p.address + ": index out of range [0, 119]");
  }
  if (naming == Naming::kRos2) {
    const std::string why = Ros2NamespaceProblem(ros2_namespace);
    if (!why.empty()) return fail("ROS 2 " + why);
  } else if (!ros2_namespace.empty()) {
    return fail("a ROS 2 namespace ('" + ros2_namespace + "') with coplan naming (it names ROS 2 topics only)");
  }
  return true;
}

std::string TransportOptions::TopicOf(wire::TopicKind k) const {
  return naming == Naming::kRos2 ? Ros2TopicName(k, ros2_namespace) : std::string(wire::TopicName(k));
}

Participant::Participant(const TransportOptions& o) : o_(o) {
  std::string why;
  if (!o.IsValid(&why)) throw TransportError(why);
  backend_ = o.vendor == Vendor::kFast ? MakeFastBackend(o) : MakeCycloneBackend(o);
}

Participant::~Participant() = default;

void Participant::SetInbound(const InboundBounds& b) {
  std::string why;
  if (!b.IsValid(&why)) throw TransportError(why);
  inbound_ = std::make_shared<const InboundBounds>(b);
}

void Participant::SetStepWindow(const StepWindow& w, std::function<int()> clock) {
  if (w.behind < 0) throw TransportError("step window: behind must be >= 0, got " + std::to_string(w.behind));
  window_ = std::make_shared<WindowState>();
  window_->w = w;
  window_->clock = std::move(clock);
}

std::vector<std::string> Participant::WriterPartitions(wire::TopicKind k, const std::vector<std::string>& asked) const {
  if (!asked.empty() || !SenderNamed(k) || sender_ < 0) return WithDefaultPartition(asked, o_.naming);
  return WithDefaultPartition({AgentPartition(sender_)}, o_.naming);
}

std::vector<std::string> Participant::ReaderPartitions(wire::TopicKind k, const std::vector<std::string>& asked) const {
  if (!asked.empty() || !SenderNamed(k)) return WithDefaultPartition(asked, o_.naming);
  // The mission's agents (SetInbound), else as many as coplan-topic lists.
  return WithDefaultPartition(
      inbound_ && inbound_->agents > 0 ? AgentPartitions(inbound_->agents) : ListedAgentPartitions(), o_.naming);
}

void Participant::LogRefused(const std::string& who, const char* topic, const std::string& why, long long n) {
  if (!IsPowerOfTen(n)) return;
  std::cerr << (who + ": refused a " + topic + " sample (" + why + "); " + std::to_string(n) + " refused so far\n");
}

}  // namespace coplan
