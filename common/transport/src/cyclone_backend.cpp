// Cyclone DDS 0.10 backend (C API). The domain is created with an explicit configuration:
// the selected interfaces only (loopback by default, with multicast forced on since Linux's lo
// has no MULTICAST flag), unicast peers, a high participant-index limit, large socket buffers,
// and XCDR1 on every writer.
#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include <dds/dds.h>

#include "coplan/transport.hpp"

#include "coplan.h"
#include "coplan_msgs.h"
#include "cyclone_std.hpp"

namespace coplan {
namespace {

// ---- plain <-> Cyclone conversions, driven by the field lists ------------------------------
// Outgoing samples point into the plain struct (no copies); they live only during dds_write.
template <class A, class B>
void Out(const A& from, B& to) {
  to = static_cast<B>(from);
}
template <class T, size_t N>
void Out(const std::array<T, N>& from, T (&to)[N]) {
  std::copy(from.begin(), from.end(), to);
}
// Any of idlc's sequence structs (dds_sequence_double, dds_sequence_long, ...).
template <class T, class S, class = decltype(std::declval<S&>()._buffer)>
void Out(const std::vector<T>& from, S& to) {
  to._buffer = const_cast<T*>(from.data());
  to._length = to._maximum = static_cast<uint32_t>(from.size());
  to._release = false;
}
inline void Out(const std::string& from, char*& to) { to = const_cast<char*>(from.c_str()); }

template <class A, class B>
void In(const A& from, B& to) {
  to = static_cast<B>(from);
}
template <class T, size_t N>
void In(const T (&from)[N], std::array<T, N>& to) {
  std::copy(from, from + N, to.begin());
}
template <class T, class S, class = decltype(std::declval<const S&>()._buffer)>
void In(const S& from, std::vector<T>& to) {
  to.assign(from._buffer, from._buffer + from._length);
}
inline void In(char* const& from, std::string& to) { to = from ? from : ""; }

#define COPLAN_TO_CYC(T, n) Out(src.n, dst.n);
#define COPLAN_FROM_CYC(T, n) In(src.n, dst.n);
#define COPLAN_CONVERTERS(Type)                                                                        \
  void ToVendor(const wire::Type& src, coplan_msg_##Type& dst) { COPLAN_FIELDS_##Type(COPLAN_TO_CYC) } \
  void FromVendor(const coplan_msg_##Type& src, wire::Type& dst) { COPLAN_FIELDS_##Type(COPLAN_FROM_CYC) }
COPLAN_ALL_TYPES(COPLAN_CONVERTERS)
#undef COPLAN_CONVERTERS
// The same fields in ROS 2's types (--naming ros2; ros2/coplan_msgs).
#define COPLAN_CONVERTERS(Type)                                                                                     \
  void ToVendor(const wire::Type& src, coplan_msgs_msg_dds__##Type##_& dst) { COPLAN_FIELDS_##Type(COPLAN_TO_CYC) } \
  void FromVendor(const coplan_msgs_msg_dds__##Type##_& src, wire::Type& dst) { COPLAN_FIELDS_##Type(COPLAN_FROM_CYC) }
COPLAN_ALL_TYPES(COPLAN_CONVERTERS)
#undef COPLAN_CONVERTERS

struct KindOps {
  const dds_topic_descriptor_t* desc;
  std::function<dds_return_t(dds_entity_t, const void*)> write;
  // cb(sample, its writer's instance handle) for each valid sample taken.
  std::function<void(dds_entity_t, const std::function<void(const void*, dds_instance_handle_t)>&)> take_all;
};

using cyclone_std::FromVendor;
using cyclone_std::ToVendor;

template <class Plain, class Vendor>
KindOps MakeOps(const dds_topic_descriptor_t* desc) {
  KindOps ops;
  ops.desc = desc;
  ops.write = [](dds_entity_t w, const void* p) {
    Vendor v{};
    ToVendor(*static_cast<const Plain*>(p), v);
    return dds_write(w, &v);
  };
  ops.take_all = [](dds_entity_t r, const std::function<void(const void*, dds_instance_handle_t)>& cb) {
    constexpr int kBatch = 16;
    void* samples[kBatch] = {nullptr};
    dds_sample_info_t infos[kBatch];
    for (;;) {
      const dds_return_t n = dds_take(r, samples, infos, kBatch, kBatch);  // loaned samples
      if (n <= 0) break;
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        Plain p;
        FromVendor(*static_cast<const Vendor*>(samples[i]), p);
        cb(&p, infos[i].publication_handle);
      }
      dds_return_loan(r, samples, n);
      if (n < kBatch) break;
    }
  };
  return ops;
}

// The types of each naming (qos.hpp): coplan's (idl/coplan.idl) and ROS 2's (coplan_msgs.idl).
const KindOps& Ops(Naming n, wire::TopicKind k) {
  static const KindOps ops[wire::kTopicKinds] = {
#define COPLAN_OPS(Type) MakeOps<wire::Type, coplan_msg_##Type>(&coplan_msg_##Type##_desc),
      COPLAN_ALL_TYPES(COPLAN_OPS)
#undef COPLAN_OPS
  };
  static const KindOps ros2[wire::kTopicKinds] = {
#define COPLAN_OPS(Type) MakeOps<wire::Type, coplan_msgs_msg_dds__##Type##_>(&coplan_msgs_msg_dds__##Type##__desc),
      COPLAN_ALL_TYPES(COPLAN_OPS)
#undef COPLAN_OPS
  };
  return (n == Naming::kRos2 ? ros2 : ops)[static_cast<int>(k)];
}

// user_data: the endpoint's USER_DATA (ROS 2 naming: its type hash, qos.hpp); empty for none.
// The ROS 2 standard messages (ros2_std.hpp), by StdKind.
const KindOps& StdOps(wire::StdKind k) {
  static const KindOps ops[wire::kStdKinds] = {
      MakeOps<wire::Odometry, nav_msgs_msg_dds__Odometry_>(&nav_msgs_msg_dds__Odometry__desc),
      MakeOps<wire::Twist, geometry_msgs_msg_dds__Twist_>(&geometry_msgs_msg_dds__Twist__desc),
      MakeOps<wire::GasSensor, olfaction_msgs_msg_dds__GasSensor_>(&olfaction_msgs_msg_dds__GasSensor__desc),
      MakeOps<wire::OccupancyGrid, nav_msgs_msg_dds__OccupancyGrid_>(&nav_msgs_msg_dds__OccupancyGrid__desc),
      MakeOps<wire::GridMap, grid_map_msgs_msg_dds__GridMap_>(&grid_map_msgs_msg_dds__GridMap__desc),
  };
  return ops[static_cast<int>(k)];
}

dds_qos_t* MakeQos(const TopicQos& t, bool writer, const std::string& user_data) {
  dds_qos_t* q = dds_create_qos();
  if (!user_data.empty()) dds_qset_userdata(q, user_data.data(), user_data.size());
  dds_qset_reliability(q, t.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_SECS(10));
  dds_qset_durability(q, t.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, t.depth);
  dds_qset_resource_limits(q, t.max_instances * t.max_samples_per_instance, t.max_instances,
                           t.max_samples_per_instance);
  if (writer) {
    dds_qset_writer_data_lifecycle(q, true);
    if (t.transient_local)
      dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, t.depth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                  DDS_LENGTH_UNLIMITED);
  }
  const dds_data_representation_id_t rep[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(q, 1, rep);
  return q;
}

struct Callbacks {
  bool named = false;  // a kind whose samples name their sender (SenderNamed): its writers' partitions are told
  const KindOps* ops = nullptr;
  SampleCallback sample;
  std::function<void()> match;
  std::atomic<int> matched{0};
  std::mutex drain;  // the listener and Poll() never drain at once
  // The partitions of the writers matched (kinds that name their sender), under drain.
  std::map<dds_instance_handle_t, std::vector<std::string>> writers;
};

// The partitions of the matched writer ih, as the reader r discovered it (empty if unknown).
std::vector<std::string> MatchedWriterPartitions(dds_entity_t r, dds_instance_handle_t ih, bool* known) {
  std::vector<std::string> out;
  dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(r, ih);
  *known = e != nullptr;
  if (!e) return out;
  uint32_t n = 0;
  char** ps = nullptr;
  if (e->qos && dds_qget_partition(e->qos, &n, &ps)) {
    for (uint32_t i = 0; i < n; ++i) {
      out.emplace_back(ps[i] ? ps[i] : "");
      dds_free(ps[i]);
    }
    dds_free(ps);
  }
  dds_builtintopic_free_endpoint(e);
  return out;
}

void OnData(dds_entity_t r, void* arg) {
  auto* cb = static_cast<Callbacks*>(arg);
  std::lock_guard<std::mutex> g(cb->drain);
  static const std::vector<std::string> kNone;
  const bool named = cb->named;
  cb->ops->take_all(r, [&](const void* p, dds_instance_handle_t ih) {
    if (!named) return cb->sample(p, kNone);
    auto it = cb->writers.find(ih);
    if (it == cb->writers.end()) {
      bool known = false;
      std::vector<std::string> parts = MatchedWriterPartitions(r, ih, &known);
      if (!known) return cb->sample(p, kNone);  // not matched (any more): the default partition's, to the admission
      it = cb->writers.emplace(ih, std::move(parts)).first;
    }
    cb->sample(p, it->second);
  });
}
void OnSubMatched(dds_entity_t, const dds_subscription_matched_status_t s, void* arg) {
  auto* cb = static_cast<Callbacks*>(arg);
  cb->matched = static_cast<int>(s.current_count);
  if (cb->match) cb->match();
}
void OnPubMatched(dds_entity_t, const dds_publication_matched_status_t s, void* arg) {
  auto* cb = static_cast<Callbacks*>(arg);
  cb->matched = static_cast<int>(s.current_count);
  if (cb->match) cb->match();
}

class CycWriter : public WriterImpl {
 public:
  CycWriter(dds_entity_t w, std::unique_ptr<Callbacks> cb) : w_(w), cb_(std::move(cb)) {}
  ~CycWriter() override { dds_delete(w_); }
  bool Write(const void* s) override { return cb_->ops->write(w_, s) == DDS_RETCODE_OK; }
  int Matched() override { return cb_->matched; }
  bool WaitForAcks(std::chrono::milliseconds t) override {
    return dds_wait_for_acks(w_, DDS_MSECS(t.count())) == DDS_RETCODE_OK;
  }

 private:
  dds_entity_t w_;
  std::unique_ptr<Callbacks> cb_;
};

class CycReader : public ReaderImpl {
 public:
  CycReader(dds_entity_t r, std::unique_ptr<Callbacks> cb) : r_(r), cb_(std::move(cb)) {}
  ~CycReader() override { dds_delete(r_); }
  int Matched() override { return cb_->matched; }
  void Poll() override { OnData(r_, cb_.get()); }

 private:
  dds_entity_t r_;
  std::unique_ptr<Callbacks> cb_;
};

// Cyclone answers a newcomer's announcement at once (a directed SPDP back), so the period only
// bounds how long a lost announcement delays discovery. Tried at 64 agents (bench/discovery.py,
// server mode, one run each): 500 ms 79 s / 1.35 GB of start-up traffic; 5 s 86 s / 1.06 GB and,
// run again, 155 s / 1.73 GB; 30 s 74 s / 0.96 GB: 2-core start-ups of 97 processes vary more
// than the period changes them, so the period stays short (4 and 16 agents start in 0.2 and
// 0.9 s with any).
constexpr int kUnicastSpdpIntervalMs = 500;

std::string Config(const TransportOptions& o) {
  std::ostringstream x;
  x << "<CycloneDDS><Domain id=\"any\"><General><Interfaces>";
  // Server mode (DiscoveryOptions): no multicast at all, discovery to the peers only.
  const bool unicast = o.discovery.mode == Discovery::kServer;
  if (o.interfaces.empty()) {
    x << "<NetworkInterface address=\"127.0.0.1\" multicast=\"" << (unicast ? "false" : "true") << "\"/>";
  } else {
    for (const auto& i : o.interfaces)
      x << "<NetworkInterface address=\"" << i << "\" multicast=\"" << (unicast ? "false" : "default") << "\"/>";
  }
  // Multicast for participant discovery only: user data goes unicast. (Fast DDS 2.9 as built
  // by Debian asserts in its statistics module when it sends user data to a multicast
  // locator a Cyclone reader advertises: seen as an abort of a Fast writer in mixed runs.)
  x << "</Interfaces><AllowMulticast>" << (unicast ? "false" : "spdp") << "</AllowMulticast></General>";
  x << "<Discovery><ParticipantIndex>";
  if (unicast && o.discovery.participant_index >= 0) x << o.discovery.participant_index;
  else x << "auto";
  x << "</ParticipantIndex><MaxAutoParticipantIndex>" << (unicast ? o.discovery.index_limit : 119)
    << "</MaxAutoParticipantIndex><Peers>";
  if (unicast && !o.discovery.index_peers.empty()) {
    // The mission's topology: a participant and the ones it exchanges data with find each other,
    // others never (a newcomer that probes every index, a tool, is answered by all: respond_to_spdp).
    for (const auto& p : o.discovery.index_peers)
      x << "<Peer address=\"" << p.address << ":" << CycloneDiscoveryPort(o.domain_id, p.index) << "\"/>";
  } else {
    const std::vector<std::string> peers =
        o.peers.empty() && o.interfaces.empty() ? std::vector<std::string>{"127.0.0.1"} : o.peers;
    for (const auto& p : peers) x << "<Peer address=\"" << p << "\"/>";
  }
  x << "</Peers>";
  // Unicast only: a participant announces itself to every index of every peer, and those that
  // hear it answer; it repeats the announcement every kUnicastSpdpIntervalMs (Cyclone's own: 30 s).
  if (unicast) x << "<SPDPInterval>" << kUnicastSpdpIntervalMs << "ms</SPDPInterval>";
  x << "</Discovery>";
  x << "<Internal><SocketReceiveBufferSize min=\"default\" max=\"" << kSocketBufferBytes << "B\"/>"
    << "<SocketSendBufferSize min=\"default\" max=\"" << kSocketBufferBytes << "B\"/></Internal>";
  if (o.security.enabled()) {
    // The builtin plugins as Debian packages them (libddsc0debian), loaded by path.
    const std::string lib = COPLAN_CYCLONE_SECURITY_LIBDIR;
    const SecurityOptions& sec = o.security;
    x << "<Security><Authentication><Library path=\"" << lib
      << "/libdds_security_auth.so\" initFunction=\"init_authentication\""
      << " finalizeFunction=\"finalize_authentication\"/><IdentityCA>file:" << sec.IdentityCa() << "</IdentityCA>"
      << "<IdentityCertificate>file:" << sec.Certificate()
      << "</IdentityCertificate><PrivateKey>file:" << sec.PrivateKey()
      << "</PrivateKey></Authentication><AccessControl><Library path=\"" << lib << "/libdds_security_ac.so\""
      << " initFunction=\"init_access_control\" finalizeFunction=\"finalize_access_control\"/><PermissionsCA>file:"
      << sec.PermissionsCa() << "</PermissionsCA><Governance>file:" << sec.Governance()
      << "</Governance><Permissions>file:" << sec.Permissions()
      << "</Permissions></AccessControl><Cryptographic><Library path=\"" << lib
      << "/libdds_security_crypto.so\" initFunction=\"init_crypto\" "
         "finalizeFunction=\"finalize_crypto\"/></Cryptographic></Security>";
  }
  x << "</Domain></CycloneDDS>";
  return x.str();
}

class CycloneBackend : public Backend {
 public:
  explicit CycloneBackend(const TransportOptions& o) : o_(o) {
    const std::string cfg = Config(o);
    domain_ = dds_create_domain(static_cast<dds_domainid_t>(o.domain_id), cfg.c_str());
    if (domain_ < 0 && domain_ != DDS_RETCODE_PRECONDITION_NOT_MET)
      throw TransportError(std::string("Cyclone DDS: cannot create domain: ") + dds_strretcode(domain_));
    pp_ = dds_create_participant(static_cast<dds_domainid_t>(o.domain_id), nullptr, nullptr);
    if (pp_ < 0) throw TransportError(std::string("Cyclone DDS: cannot create participant: ") + dds_strretcode(pp_));
    pub_reader_ = dds_create_reader(pp_, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
    sub_reader_ = dds_create_reader(pp_, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  }
  ~CycloneBackend() override {
    dds_delete(pp_);
    if (domain_ > 0) dds_delete(domain_);
  }

  dds_entity_t TopicFor(wire::TopicKind k) {
    std::lock_guard<std::mutex> g(m_);
    auto it = topics_.find(k);
    if (it != topics_.end()) return it->second;
    const dds_entity_t t = dds_create_topic(pp_, Ops(o_.naming, k).desc, o_.TopicOf(k).c_str(), nullptr, nullptr);
    if (t < 0) throw TransportError("Cyclone DDS: cannot create topic " + o_.TopicOf(k) + ": " + dds_strretcode(t));
    topics_[k] = t;
    return t;
  }

  // The publisher (subscriber) of a set of partitions, created once per set; the participant
  // itself (its implicit publisher and subscriber) for the default partition.
  dds_entity_t ParentFor(const std::vector<std::string>& parts, bool writer) {
    if (parts.empty()) return pp_;
    std::lock_guard<std::mutex> g(m_);
    dds_entity_t& e = (writer ? pubs_ : subs_)[parts];
    if (e <= 0) {
      std::vector<const char*> names;
      for (const auto& n : parts) names.push_back(n.c_str());
      dds_qos_t* q = dds_create_qos();
      dds_qset_partition(q, static_cast<uint32_t>(names.size()), names.data());
      e = writer ? dds_create_publisher(pp_, q, nullptr) : dds_create_subscriber(pp_, q, nullptr);
      dds_delete_qos(q);
      if (e < 0) {
        const dds_return_t rc = e;
        e = 0;
        throw TransportError(std::string("Cyclone DDS: cannot create a ") + (writer ? "publisher" : "subscriber") +
                             InPartitions(parts) + ": " + dds_strretcode(rc));
      }
    }
    return e;
  }

  std::unique_ptr<WriterImpl> CreateWriter(wire::TopicKind k, const std::vector<std::string>& partitions,
                                           std::function<void()> on_match) override {
    auto cb = std::make_unique<Callbacks>();
    cb->named = SenderNamed(k);
    cb->ops = &Ops(o_.naming, k);
    cb->match = std::move(on_match);
    dds_qos_t* q = MakeQos(o_.naming == Naming::kRos2 ? KeylessQos(QosFor(k), true) : QosFor(k), true, UserData(k));
    dds_listener_t* l = dds_create_listener(cb.get());
    dds_lset_publication_matched(l, OnPubMatched);
    const dds_entity_t w = dds_create_writer(ParentFor(partitions, true), TopicFor(k), q, l);
    dds_delete_listener(l);
    dds_delete_qos(q);
    if (w < 0)
      throw TransportError("Cyclone DDS: cannot create writer on " + o_.TopicOf(k) + InPartitions(partitions) + ": " +
                           dds_strretcode(w));
    return std::make_unique<CycWriter>(w, std::move(cb));
  }

  std::unique_ptr<ReaderImpl> CreateReader(wire::TopicKind k, const std::vector<std::string>& partitions,
                                           SampleCallback on_sample, std::function<void()> on_match,
                                           bool best_effort) override {
    auto cb = std::make_unique<Callbacks>();
    cb->named = SenderNamed(k);
    cb->ops = &Ops(o_.naming, k);
    cb->sample = std::move(on_sample);
    cb->match = std::move(on_match);
    const TopicQos q0 = ReaderQos(best_effort ? WatcherQosFor(k) : QosFor(k));
    dds_qos_t* q = MakeQos(o_.naming == Naming::kRos2 ? KeylessQos(q0, false) : q0, false, UserData(k));
    dds_listener_t* l = dds_create_listener(cb.get());
    dds_lset_data_available(l, OnData);
    dds_lset_subscription_matched(l, OnSubMatched);
    const dds_entity_t r = dds_create_reader(ParentFor(partitions, false), TopicFor(k), q, l);
    dds_delete_listener(l);
    dds_delete_qos(q);
    if (r < 0)
      throw TransportError("Cyclone DDS: cannot create reader on " + o_.TopicOf(k) + InPartitions(partitions) + ": " +
                           dds_strretcode(r));
    return std::make_unique<CycReader>(r, std::move(cb));
  }

  std::unique_ptr<WriterImpl> CreateStdWriter(wire::StdKind k, const std::string& topic, bool latched,
                                              std::function<void()> on_match) override {
    auto cb = std::make_unique<Callbacks>();
    cb->ops = &StdOps(k);
    cb->match = std::move(on_match);
    dds_qos_t* q = MakeQos(StdQos(true, latched), true, "");
    dds_listener_t* l = dds_create_listener(cb.get());
    dds_lset_publication_matched(l, OnPubMatched);
    const dds_entity_t w = dds_create_writer(pp_, StdTopicFor(k, topic), q, l);
    dds_delete_listener(l);
    dds_delete_qos(q);
    if (w < 0) throw TransportError("Cyclone DDS: cannot create writer on " + topic + ": " + dds_strretcode(w));
    return std::make_unique<CycWriter>(w, std::move(cb));
  }

  std::unique_ptr<ReaderImpl> CreateStdReader(wire::StdKind k, const std::string& topic, SampleCallback on_sample,
                                              std::function<void()> on_match) override {
    auto cb = std::make_unique<Callbacks>();
    cb->ops = &StdOps(k);
    cb->sample = std::move(on_sample);
    cb->match = std::move(on_match);
    dds_qos_t* q = MakeQos(StdQos(false, false), false, "");
    dds_listener_t* l = dds_create_listener(cb.get());
    dds_lset_data_available(l, OnData);
    dds_lset_subscription_matched(l, OnSubMatched);
    const dds_entity_t r = dds_create_reader(pp_, StdTopicFor(k, topic), q, l);
    dds_delete_listener(l);
    dds_delete_qos(q);
    if (r < 0) throw TransportError("Cyclone DDS: cannot create reader on " + topic + ": " + dds_strretcode(r));
    return std::make_unique<CycReader>(r, std::move(cb));
  }

  dds_entity_t StdTopicFor(wire::StdKind k, const std::string& name) {
    std::lock_guard<std::mutex> g(m_);
    auto it = std_topics_.find(name);
    if (it != std_topics_.end()) return it->second;
    const dds_entity_t t = dds_create_topic(pp_, StdOps(k).desc, name.c_str(), nullptr, nullptr);
    if (t < 0) throw TransportError("Cyclone DDS: cannot create topic " + name + ": " + dds_strretcode(t));
    std_topics_[name] = t;
    return t;
  }

  std::string UserData(wire::TopicKind k) const { return o_.naming == Naming::kRos2 ? Ros2UserData(k) : ""; }

  std::vector<DiscoveredTopic> Topics() override {
    std::lock_guard<std::mutex> g(m_);
    for (dds_entity_t rd : {pub_reader_, sub_reader_}) {
      void* samples[32] = {nullptr};
      dds_sample_info_t infos[32];
      const dds_return_t n = dds_read(rd, samples, infos, 32, 32);
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
        seen_.insert({e->topic_name ? e->topic_name : "", e->type_name ? e->type_name : ""});
      }
      if (n > 0) dds_return_loan(rd, samples, n);
    }
    std::vector<DiscoveredTopic> out;
    for (const auto& t : seen_) out.push_back({t.first, t.second});
    return out;
  }

 private:
  const TransportOptions o_;
  dds_entity_t domain_ = 0, pp_ = 0, pub_reader_ = 0, sub_reader_ = 0;
  std::mutex m_;
  std::map<wire::TopicKind, dds_entity_t> topics_;
  std::map<std::string, dds_entity_t> std_topics_;
  std::map<std::vector<std::string>, dds_entity_t> pubs_, subs_;
  std::set<std::pair<std::string, std::string>> seen_;
};

}  // namespace

std::unique_ptr<Backend> MakeCycloneBackend(const TransportOptions& o) { return std::make_unique<CycloneBackend>(o); }

}  // namespace coplan
