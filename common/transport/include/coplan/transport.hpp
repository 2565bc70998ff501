// Vendor-neutral DDS transport: a participant, typed writers and typed readers over the plain
// structs of messages.hpp. Two backends (Fast DDS, Cyclone DDS) are compiled into every
// program and chosen at run time. Loopback only unless interfaces are given.
#pragma once
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "coplan/inbound.hpp"
#include "coplan/messages.hpp"
#include "coplan/qos.hpp"
#include "coplan/ros2_std.hpp"

namespace coplan {

enum class Vendor { kFast, kCyclone };
bool ParseVendor(const std::string& s, Vendor* v);
const char* VendorName(Vendor v);

class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// DDS Security with the OMG builtin plugins (authentication PKI-DH, access control
// Permissions, crypto AES-GCM-GMAC) from a mission's material (deploy/security/make-pki.sh).
struct SecurityOptions {
  std::string dir;       // empty: an unauthenticated participant (as without security)
  std::string identity;  // the participant's identity, its folder in dir (e.g. coplan-agent-2)
  bool enabled() const { return !dir.empty(); }
  std::string IdentityCa() const { return dir + "/identity_ca.pem"; }
  std::string PermissionsCa() const { return dir + "/permissions_ca.pem"; }
  std::string Governance() const { return dir + "/governance.p7s"; }
  std::string Certificate() const { return dir + "/" + identity + "/cert.pem"; }
  std::string PrivateKey() const { return dir + "/" + identity + "/key.pem"; }
  std::string Permissions() const { return dir + "/" + identity + "/permissions.p7s"; }
};

// Empty when the material of s is usable: the CAs, the certificate (valid now, issued by the
// identity CA), the private key (matching it), governance and permissions (signed by the
// permissions CA, unaltered). Else what is wrong, naming the file.
std::string SecurityProblem(const SecurityOptions& s);

// Participant discovery (--discovery; docs/DEPLOYING.md, "DDS"; docs/SCALING.md):
//  kSimple: the vendors' own SPDP (multicast on the interfaces, unicast probes to the peers);
//  kServer: Fast DDS participants are clients of two discovery servers, a primary and a backup
//  (coplan-discovery, which coplan-launch starts), and send their discovery to them only; Cyclone
//  DDS ones send theirs to the peers only, no multicast, probing participant indices
//  0..index_limit on each, or, as coplan-launch sets them, to the participants they exchange
//  data with, each at its own index (index_peers; Cyclone has no server).
enum class Discovery { kSimple, kServer };
struct DiscoveryOptions {
  Discovery mode = Discovery::kSimple;
  std::string server_host = "127.0.0.1";  // Fast DDS: the IPv4 address both servers listen on
  int server_id = -1;                     // >= 0: this participant is discovery server 0 or 1 (Fast DDS)
  int index_limit = 119;                  // Cyclone: the highest participant index probed per peer
  // Cyclone, server mode, a mission's topology (coplan-launch: the processes a process exchanges
  // data with): this participant's own index, and the participants it announces itself to, each
  // at its index on its host. Empty: every index up to index_limit on every peer.
  int participant_index = -1;  // -1: the lowest free one
  struct IndexPeer {
    std::string address;  // IPv4
    int index = 0;
  };
  std::vector<IndexPeer> index_peers;
};
// The unicast discovery port of Cyclone DDS participant `index` on domain `domain` (the DDSI
// defaults: 7400 + 250 domain + 10 + 2 index).
int CycloneDiscoveryPort(int domain, int index);
constexpr int kDiscoveryServers = 2;  // a primary and a backup
// The UDP port discovery server `server` listens on for domain `domain`: Fast DDS's default
// server port (11811) plus 4 per domain, so missions on different domains never share one.
int DiscoveryServerPort(int domain, int server);

struct TransportOptions {
  Vendor vendor = Vendor::kFast;
  int domain_id = 0;  // 0..232 (RTPS port mapping limit)
  // Network interfaces by IPv4 address (e.g. "10.0.0.2"). Empty = loopback only (127.0.0.1).
  std::vector<std::string> interfaces;
  // Unicast discovery peers (IPv4 addresses). Empty = 127.0.0.1 when on loopback.
  std::vector<std::string> peers;
  std::string name = "coplan";  // participant name (shows in discovery tools)
  SecurityOptions security;
  DiscoveryOptions discovery;
  Naming naming = Naming::kCoplan;  // topic and type names on the wire (qos.hpp)
  std::string ros2_namespace;       // kRos2: topics rt/<ns>/coplan/...; "" = none
  // The DDS topic of kind k under this naming.
  std::string TopicOf(wire::TopicKind k) const;
  bool IsValid(std::string* error) const;
};

// Backend-side handles (type-erased; implemented per vendor).
using SampleCallback = std::function<void(const void* sample, const std::vector<std::string>& writer_partitions)>;
class WriterImpl {
 public:
  virtual ~WriterImpl() = default;
  virtual bool Write(const void* sample) = 0;
  virtual int Matched() = 0;
  // Blocks until every matched reliable reader acknowledged what was written, or timeout.
  virtual bool WaitForAcks(std::chrono::milliseconds timeout) = 0;
};
class ReaderImpl {
 public:
  virtual ~ReaderImpl() = default;
  virtual int Matched() = 0;
  // Drains the middleware's reader cache into on_sample (also done by the data listener; the
  // two never run at once, so delivery order is kept). Guards against a missed notification.
  virtual void Poll() = 0;
};
struct DiscoveredTopic {
  std::string topic, type;
  bool operator==(const DiscoveredTopic& o) const { return topic == o.topic && type == o.type; }
};
class Backend {
 public:
  virtual ~Backend() = default;
  // on_match is called (from a middleware thread) whenever the matched count may have changed.
  // partitions: the DDS partitions of the endpoint's publisher or subscriber (empty: the
  // default partition).
  virtual std::unique_ptr<WriterImpl> CreateWriter(wire::TopicKind k, const std::vector<std::string>& partitions,
                                                   std::function<void()> on_match) = 0;
  // on_sample receives a pointer to the plain struct of kind k and the partitions of the writer
  // that wrote it (as discovered), both valid during the call. The partitions are told for the
  // kinds whose samples name their sender (SenderNamed, qos.hpp); for the others, and for a writer
  // the backend does not know, they are empty.
  // best_effort: a watcher's reader (best effort, volatile): the mission's writers neither repair
  // nor keep history for it (mission_tap.hpp).
  virtual std::unique_ptr<ReaderImpl> CreateReader(wire::TopicKind k, const std::vector<std::string>& partitions,
                                                   SampleCallback on_sample, std::function<void()> on_match,
                                                   bool best_effort = false) = 0;
  // The ROS 2 standard messages (ros2_std.hpp) on a ROS 2 topic (rt/...), in the default
  // partition, keyless, XCDR1, with StdQos: on_sample receives the plain struct of kind k.
  virtual std::unique_ptr<WriterImpl> CreateStdWriter(wire::StdKind k, const std::string& topic, bool latched,
                                                      std::function<void()> on_match) = 0;
  virtual std::unique_ptr<ReaderImpl> CreateStdReader(wire::StdKind k, const std::string& topic,
                                                      SampleCallback on_sample, std::function<void()> on_match) = 0;
  virtual std::vector<DiscoveredTopic> Topics() = 0;
};

std::unique_ptr<Backend> MakeFastBackend(const TransportOptions& o);
std::unique_ptr<Backend> MakeCycloneBackend(const TransportOptions& o);

// Set when the process was asked to stop (SIGTERM or SIGINT, once InstallStopHandler ran):
// every transport wait then returns within kStopPollMs, so the process can write what it has.
std::atomic<bool>& StopRequested();
void InstallStopHandler();
constexpr std::chrono::milliseconds kStopPollMs{50};

// Waits on a condition under a mutex with a deadline (the one wait primitive of the transport).
class Signal {
 public:
  void Notify() {
    {
      std::lock_guard<std::mutex> l(m_);
      ++gen_;
    }
    cv_.notify_all();
  }
  template <class Pred>
  bool WaitFor(std::chrono::steady_clock::duration timeout, Pred pred) {
    std::unique_lock<std::mutex> l(m_);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (pred()) return true;
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= std::chrono::steady_clock::duration::zero() || StopRequested().load()) return false;
      if (cv_.wait_for(l, std::min<std::chrono::steady_clock::duration>(left, kStopPollMs), [&] { return pred(); }))
        return true;
    }
  }
  std::mutex& mutex() { return m_; }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  long long gen_ = 0;
};

template <class T>
class Writer {
 public:
  explicit Writer(std::unique_ptr<WriterImpl> impl, std::shared_ptr<Signal> match)
      : impl_(std::move(impl)), match_(std::move(match)) {}
  // False when the middleware refused the sample (counted in failed()).
  bool Write(const T& s) {
    const bool ok = impl_->Write(&s);
    if (!ok) ++failed_;
    return ok;
  }
  long long failed() const { return failed_; }
  int Matched() { return impl_->Matched(); }
  bool WaitForAcks(std::chrono::milliseconds timeout) { return impl_->WaitForAcks(timeout); }
  // Waits until at least n readers are matched.
  bool WaitForMatched(int n, std::chrono::milliseconds timeout) {
    return match_->WaitFor(timeout, [&] { return impl_->Matched() >= n; });
  }

 private:
  std::unique_ptr<WriterImpl> impl_;
  std::shared_ptr<Signal> match_;
  long long failed_ = 0;
};

template <class T>
class Reader {
 public:
  // Samples are queued (up to max_queue, oldest dropped and counted) and, if set, passed to cb.
  struct State {
    Signal signal;
    std::deque<T> queue;
    size_t max_queue = 4096;
    long long dropped = 0;
    long long refused = 0;         // inadmissible samples (Participant::SetInbound, SetStepWindow), never queued
    long long refused_window = 0;  // of which outside the step window
    std::map<std::string, long long> refused_reasons;  // per RefusalReason
    std::function<void(const T&)> cb;
    std::function<bool(const T&)> mine;  // CountRefusedFor
    long long refused_mine = 0;
    // An admitted sample: to cb, then queued (the oldest dropped and counted beyond max_queue).
    void Deliver(const T& s) {
      if (cb) cb(s);
      if (max_queue == 0) return;
      {
        std::lock_guard<std::mutex> g(signal.mutex());
        if (queue.size() >= max_queue) {
          queue.pop_front();
          ++dropped;
        }
        queue.push_back(s);
      }
      signal.Notify();
    }
  };
  Reader(std::shared_ptr<State> st, std::shared_ptr<Signal> match) : st_(std::move(st)), match_(std::move(match)) {}
  void Attach(std::unique_ptr<ReaderImpl> impl) { impl_ = std::move(impl); }
  int Matched() { return impl_->Matched(); }
  bool WaitForMatched(int n, std::chrono::milliseconds timeout) {
    return match_->WaitFor(timeout, [&] { return impl_->Matched() >= n; });
  }
  // Takes the oldest queued sample, waiting up to timeout for one.
  bool Take(T* out, std::chrono::steady_clock::duration timeout) {
    return TakeIf(out, timeout, [](const T&) { return true; });
  }
  // Takes the oldest queued sample that satisfies pred (others stay queued), waiting up to
  // timeout (to the clock's resolution: a real-time consensus exchange has under 2 ms); the
  // middleware cache is drained every kPollPeriod while waiting.
  template <class Pred>
  bool TakeIf(T* out, std::chrono::steady_clock::duration timeout, Pred pred) {
    constexpr std::chrono::milliseconds kPollPeriod{20};
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    bool found = false;
    auto scan = [&] {
      for (auto it = st_->queue.begin(); it != st_->queue.end(); ++it) {
        if (pred(*it)) {
          *out = std::move(*it);
          st_->queue.erase(it);
          found = true;
          return true;
        }
      }
      return false;
    };
    for (;;) {
      const auto now = std::chrono::steady_clock::now();
      const std::chrono::steady_clock::duration left = deadline - now;
      if (st_->signal.WaitFor(std::max(std::chrono::steady_clock::duration::zero(),
                                       std::min<std::chrono::steady_clock::duration>(left, kPollPeriod)),
                              scan))
        return true;
      if (now >= deadline || StopRequested().load()) return found;
      impl_->Poll();
    }
  }
  // Calls f on every queued sample (under the queue's lock; f must not call back into the reader).
  template <class F>
  void ForEach(F f) {
    std::lock_guard<std::mutex> g(st_->signal.mutex());
    for (const T& s : st_->queue) f(s);
  }
  // Removes every queued sample that satisfies pred; returns how many.
  template <class Pred>
  size_t Discard(Pred pred) {
    std::lock_guard<std::mutex> g(st_->signal.mutex());
    const size_t before = st_->queue.size();
    st_->queue.erase(std::remove_if(st_->queue.begin(), st_->queue.end(), pred), st_->queue.end());
    return before - st_->queue.size();
  }
  long long dropped() {
    std::lock_guard<std::mutex> g(st_->signal.mutex());
    return st_->dropped;
  }
  long long refused() {
    std::lock_guard<std::mutex> g(st_->signal.mutex());
    return st_->refused;
  }
  // The refused samples this reader's process answers for (several processes read one sample: a
  // formation's agents each refuse a bad waypoint, and one of them should count it).
  void CountRefusedFor(std::function<bool(const T&)> mine) {
    std::lock_guard<std::mutex> g(st_->signal.mutex());
    st_->mine = std::move(mine);
  }
  long long refused_mine() {
    std::lock_guard<std::mutex> g(st_->signal.mutex());
    return st_->refused_mine;
  }
  std::map<std::string, long long> refused_reasons() {
    std::lock_guard<std::mutex> g(st_->signal.mutex());
    return st_->refused_reasons;
  }

 private:
  std::shared_ptr<State> st_;
  std::shared_ptr<Signal> match_;
  std::unique_ptr<ReaderImpl> impl_;
};

class Participant {
 public:
  // Throws TransportError (bad options, middleware refused).
  explicit Participant(const TransportOptions& o);
  ~Participant();
  const TransportOptions& options() const { return o_; }
  // From now on, readers created here drop (count, and log on stderr the 1st, 10th, 100th...)
  // every sample outside the mission's bounds (inbound.hpp). Throws TransportError on bad bounds.
  void SetInbound(const InboundBounds& b);
  // From now on, readers created here also drop samples outside the step window w around the
  // step the process is at (AtStep) and beyond the mission's step that `clock` gives (the wall
  // clock's in realtime, the agents' evidence in lockstep; inbound.hpp).
  void SetStepWindow(const StepWindow& w, std::function<int()> clock = nullptr);
  // The step the process is at (its loop's), for the step window.
  void AtStep(int k) {
    if (window_) window_->current.store(k);
  }

  // This process is agent `agent`: its writers of the kinds that name their sender (SenderNamed,
  // qos.hpp) go in AgentPartition(agent) unless told otherwise. Before any such writer.
  void SetSender(int agent) { sender_ = agent; }
  // A sample naming another sender is admitted from the writers of this agent's partition (a
  // relayed reading: the replicas' reference's, replica_link.hpp); -1: from none (the default).
  void TrustRelaysFrom(int agent) { relayer_->store(agent); }

  // partitions: see qos.hpp (Waypoint travels in its formation's partition, the kinds that name
  // their sender in the sender's); empty = that rule (the default partition for the rest).
  template <class T>
  std::unique_ptr<Writer<T>> CreateWriter(const std::vector<std::string>& partitions = {}) {
    auto match = std::make_shared<Signal>();
    auto impl = backend_->CreateWriter(wire::Traits<T>::kind, WriterPartitions(wire::Traits<T>::kind, partitions),
                                       [match] { match->Notify(); });
    return std::make_unique<Writer<T>>(std::move(impl), match);
  }

  // max_queue: samples kept for Take (oldest dropped and counted); 0 = none, cb alone sees them.
  // best_effort: a watcher's reader (Backend::CreateReader).
  template <class T>
  std::unique_ptr<Reader<T>> CreateReader(std::function<void(const T&)> cb = nullptr,
                                          const std::vector<std::string>& partitions = {}, size_t max_queue = 4096,
                                          bool best_effort = false) {
    auto st = std::make_shared<typename Reader<T>::State>();
    st->cb = std::move(cb);
    st->max_queue = max_queue;
    auto match = std::make_shared<Signal>();
    auto reader = std::make_unique<Reader<T>>(st, match);
    reader->Attach(backend_->CreateReader(
        wire::Traits<T>::kind, ReaderPartitions(wire::Traits<T>::kind, partitions),
        [st, bounds = inbound_, window = window_, relayer = relayer_, who = o_.name](
            const void* p, const std::vector<std::string>& writer_partitions) {
          const T& s = *static_cast<const T*>(p);
          if (bounds || window) {
            std::string why = bounds ? WhyInadmissible(s, *bounds) : "";
            if constexpr (wire::NamesSender<T>::value)
              if (why.empty() && bounds)
                why = WhyNotFromSender(wire::SenderOf(s), writer_partitions,
                                       std::is_same<T, wire::Measurement>::value ? relayer->load() : -1);
            const bool in_bounds = why.empty();
            if constexpr (wire::HasStep<T>::value)
              if (in_bounds && window && Windowed(wire::Traits<T>::kind))
                why = WhyOutsideWindow(static_cast<int>(s.step), window->current.load(),
                                       window->clock ? window->clock() : -1, window->w);
            if (!why.empty()) {
              long long n;  // of its kind (out of bounds, outside the window): each kind's first is logged
              {
                std::lock_guard<std::mutex> g(st->signal.mutex());
                ++st->refused;
                ++st->refused_reasons[RefusalReason(why)];
                if (st->mine && st->mine(s)) ++st->refused_mine;
                n = in_bounds ? ++st->refused_window : st->refused - st->refused_window;
              }
              LogRefused(who, wire::Traits<T>::topic, why, n);
              return;
            }
          }
          st->Deliver(s);
        },
        [match] { match->Notify(); }, best_effort));
    return reader;
  }

  // A ROS 2 standard message's writer or reader on a ROS 2 topic (wire::Ros2Topic; Backend's
  // CreateStdWriter). latched: transient-local, depth 1 (a map, as ROS 2 map publishers do).
  template <class T>
  std::unique_ptr<Writer<T>> CreateStdWriter(const std::string& topic, bool latched = false) {
    auto match = std::make_shared<Signal>();
    auto impl = backend_->CreateStdWriter(wire::StdTraits<T>::kind, topic, latched, [match] { match->Notify(); });
    return std::make_unique<Writer<T>>(std::move(impl), match);
  }
  template <class T>
  std::unique_ptr<Reader<T>> CreateStdReader(const std::string& topic, std::function<void(const T&)> cb = nullptr,
                                             size_t max_queue = 256) {
    auto st = std::make_shared<typename Reader<T>::State>();
    st->cb = std::move(cb);
    st->max_queue = max_queue;
    auto match = std::make_shared<Signal>();
    auto reader = std::make_unique<Reader<T>>(st, match);
    reader->Attach(backend_->CreateStdReader(
        wire::StdTraits<T>::kind, topic,
        [st](const void* p, const std::vector<std::string>&) { st->Deliver(*static_cast<const T*>(p)); },
        [match] { match->Notify(); }));
    return reader;
  }

  // Topics seen on the domain (own and remote), as discovered so far.
  std::vector<DiscoveredTopic> Topics() { return backend_->Topics(); }

 private:
  static void LogRefused(const std::string& who, const char* topic, const std::string& why, long long n);
  struct WindowState {
    StepWindow w;
    std::function<int()> clock;
    std::atomic<int> current{-1};
  };
  // The partitions of an endpoint of kind k asked for with `asked` (qos.hpp's rule when empty).
  std::vector<std::string> WriterPartitions(wire::TopicKind k, const std::vector<std::string>& asked) const;
  std::vector<std::string> ReaderPartitions(wire::TopicKind k, const std::vector<std::string>& asked) const;
  TransportOptions o_;
  int sender_ = -1;
  std::shared_ptr<std::atomic<int>> relayer_ = std::make_shared<std::atomic<int>>(-1);
  std::shared_ptr<const InboundBounds> inbound_;
  std::shared_ptr<WindowState> window_;
  std::unique_ptr<Backend> backend_;
};

}  // namespace coplan
