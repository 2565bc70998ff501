// Fast DDS 2.9 backend. Transports are set in code (no XML profiles): UDPv4 only, bound to the
// selected interfaces (loopback by default), big socket buffers, unicast initial peers.
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <set>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "coplan/fast_convert.hpp"
#include "coplan/fast_std_convert.hpp"
#include "coplan/transport.hpp"

#include "coplanPubSubTypes.h"
#include "coplan_msgsPubSubTypes.h"
#include "ros2_stdPubSubTypes.h"

namespace coplan {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;
using fast::FromVendor;
using fast::ToVendor;

// ---- per-kind type support ------------------------------------------------------------------
struct KindOps {
  std::function<fdds::TypeSupport()> make_type;
  std::function<bool(fdds::DataWriter*, const void*)> write;
  // cb(sample, the writer's GUID) for each valid sample taken.
  std::function<void(fdds::DataReader*, const std::function<void(const void*, const frtps::GUID_t&)>&)> take_all;
};

template <class Plain, class Vendor, class PubSub>
KindOps MakeOps() {
  KindOps ops;
  ops.make_type = [] { return fdds::TypeSupport(new PubSub()); };
  ops.write = [](fdds::DataWriter* w, const void* p) {
    Vendor v;
    ToVendor(*static_cast<const Plain*>(p), v);
    return w->write(&v);  // DataWriter::write(void*) returns bool in Fast DDS 2.9
  };
  ops.take_all = [](fdds::DataReader* r, const std::function<void(const void*, const frtps::GUID_t&)>& cb) {
    Vendor v;
    fdds::SampleInfo info;
    while (r->take_next_sample(&v, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      Plain p;
      FromVendor(v, p);
      cb(&p, info.sample_identity.writer_guid());
    }
  };
  return ops;
}

// The types of each naming (qos.hpp): coplan's (idl/coplan.idl) and ROS 2's (coplan_msgs.idl).
const KindOps& Ops(Naming n, wire::TopicKind k) {
  static const KindOps ops[wire::kTopicKinds] = {
#define COPLAN_OPS(Type) MakeOps<wire::Type, coplan::msg::Type, coplan::msg::Type##PubSubType>(),
      COPLAN_ALL_TYPES(COPLAN_OPS)
#undef COPLAN_OPS
  };
  static const KindOps ros2[wire::kTopicKinds] = {
#define COPLAN_OPS(Type) \
  MakeOps<wire::Type, coplan_msgs::msg::dds_::Type##_, coplan_msgs::msg::dds_::Type##_PubSubType>(),
      COPLAN_ALL_TYPES(COPLAN_OPS)
#undef COPLAN_OPS
  };
  return (n == Naming::kRos2 ? ros2 : ops)[static_cast<int>(k)];
}

// The ROS 2 standard messages (ros2_std.hpp), by StdKind.
const KindOps& StdOps(wire::StdKind k) {
  using namespace fast::ros2;
  static const KindOps ops[wire::kStdKinds] = {
      MakeOps<wire::Odometry, nm::Odometry_, nm::Odometry_PubSubType>(),
      MakeOps<wire::Twist, gm::Twist_, gm::Twist_PubSubType>(),
      MakeOps<wire::GasSensor, om::GasSensor_, om::GasSensor_PubSubType>(),
      MakeOps<wire::OccupancyGrid, nm::OccupancyGrid_, nm::OccupancyGrid_PubSubType>(),
      MakeOps<wire::GridMap, gmm::GridMap_, gmm::GridMap_PubSubType>(),
  };
  return ops[static_cast<int>(k)];
}

// ---- listeners -------------------------------------------------------------------------------
class WriterListener : public fdds::DataWriterListener {
 public:
  explicit WriterListener(std::function<void()> f) : f_(std::move(f)) {}
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matched_ = s.current_count;
    if (f_) f_();
  }
  std::atomic<int> matched_{0};

 private:
  std::function<void()> f_;
};

class ParticipantListener : public fdds::DomainParticipantListener {
 public:
  // Fast DDS tells a remote writer's discovery (with its partitions) before it pairs the writer
  // with the local readers (PDP::addWriterProxyData), so a writer's samples always find it here.
  void on_publisher_discovery(fdds::DomainParticipant*, frtps::WriterDiscoveryInfo&& info) override {
    Add(info.info.topicName().to_string(), info.info.typeName().to_string());
    if (info.status == frtps::WriterDiscoveryInfo::REMOVED_WRITER) Forget(info.info.guid());
    else Register(info.info.guid(), info.info.m_qos.m_partition.names());
  }
  void on_subscriber_discovery(fdds::DomainParticipant*, frtps::ReaderDiscoveryInfo&& info) override {
    Add(info.info.topicName().to_string(), info.info.typeName().to_string());
  }
  // The partitions of the writers known (remote ones as discovered, local ones as created).
  void Register(const frtps::GUID_t& g, std::vector<std::string> partitions) {
    auto p = std::make_shared<const std::vector<std::string>>(std::move(partitions));
    std::lock_guard<std::mutex> l(m_);
    writers_[g] = std::move(p);
  }
  void Forget(const frtps::GUID_t& g) {
    std::lock_guard<std::mutex> l(m_);
    writers_.erase(g);
  }
  // Null for a writer not known (the default partition's, to the admission). Shared, not copied:
  // it is asked for every sample of the kinds that name their sender.
  std::shared_ptr<const std::vector<std::string>> PartitionsOf(const frtps::GUID_t& g) {
    std::lock_guard<std::mutex> l(m_);
    const auto it = writers_.find(g);
    return it == writers_.end() ? nullptr : it->second;
  }
  std::vector<DiscoveredTopic> Topics() {
    std::lock_guard<std::mutex> g(m_);
    std::vector<DiscoveredTopic> out;
    for (const auto& t : seen_) out.push_back({t.first, t.second});
    return out;
  }

 private:
  void Add(const std::string& t, const std::string& ty) {
    std::lock_guard<std::mutex> g(m_);
    seen_.insert({t, ty});
  }
  std::mutex m_;
  std::set<std::pair<std::string, std::string>> seen_;
  std::map<frtps::GUID_t, std::shared_ptr<const std::vector<std::string>>> writers_;
};

class ReaderListener : public fdds::DataReaderListener {
 public:
  // writers: the participant's, for the kinds that name their sender (null for the others).
  ReaderListener(const KindOps& ops, SampleCallback s, std::function<void()> m, ParticipantListener* writers)
      : ops_(ops), sample_(std::move(s)), match_(std::move(m)), writers_(writers) {}
  void on_data_available(fdds::DataReader* r) override { Drain(r); }
  // Called by the listener and by Poll. Neither ever blocks on drain_: Fast DDS calls
  // on_data_available with the reader's own lock held and take() acquires that lock, so a
  // blocking drain_ would invert the order (measured: lockstep stalls under CPU load). A caller
  // that finds drain_ held leaves pending_ set; the holder takes again before it leaves, and
  // checks once more after unlocking, so nothing that arrived is left in the cache.
  void Drain(fdds::DataReader* r) {
    pending_.store(true);
    while (pending_.load()) {
      std::unique_lock<std::mutex> g(drain_, std::try_to_lock);
      if (!g.owns_lock()) return;
      while (pending_.exchange(false))
        ops_.take_all(r, [this](const void* p, const frtps::GUID_t& g) {
          static const std::vector<std::string> kNone;
          if (!writers_) return sample_(p, kNone);
          const auto parts = writers_->PartitionsOf(g);
          sample_(p, parts ? *parts : kNone);
        });
    }
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    matched_ = s.current_count;
    if (match_) match_();
  }
  std::atomic<int> matched_{0};

 private:
  std::mutex drain_;
  std::atomic<bool> pending_{false};
  const KindOps& ops_;
  SampleCallback sample_;
  std::function<void()> match_;
  ParticipantListener* writers_;  // the participant's, for the kinds that name their sender
};

// ---- QoS from the table ----------------------------------------------------------------------
template <class Q>
void ApplyCommon(const TopicQos& t, Q& q) {
  q.reliability().kind = t.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = t.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = t.depth;
  q.resource_limits().max_instances = t.max_instances;
  q.resource_limits().max_samples_per_instance = t.max_samples_per_instance;
  q.resource_limits().max_samples = t.max_instances * t.max_samples_per_instance;
}

class FastWriter : public WriterImpl {
 public:
  FastWriter(fdds::Publisher* pub, fdds::DataWriter* w, std::unique_ptr<WriterListener> l, const KindOps& ops)
      : pub_(pub), w_(w), l_(std::move(l)), ops_(ops) {}
  ~FastWriter() override {
    w_->set_listener(nullptr);
    pub_->delete_datawriter(w_);
  }
  bool Write(const void* s) override { return ops_.write(w_, s); }
  int Matched() override { return l_->matched_; }
  bool WaitForAcks(std::chrono::milliseconds t) override {
    const auto ms = t.count();
    return w_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(static_cast<int32_t>(ms / 1000),
                                                                       static_cast<uint32_t>((ms % 1000) * 1000000))) ==
           ReturnCode_t::RETCODE_OK;
  }

 private:
  fdds::Publisher* pub_;
  fdds::DataWriter* w_;
  std::unique_ptr<WriterListener> l_;
  const KindOps& ops_;
};

class FastReader : public ReaderImpl {
 public:
  FastReader(fdds::Subscriber* sub, fdds::DataReader* r, std::unique_ptr<ReaderListener> l)
      : sub_(sub), r_(r), l_(std::move(l)) {}
  ~FastReader() override {
    r_->set_listener(nullptr);
    sub_->delete_datareader(r_);
  }
  int Matched() override { return l_->matched_; }
  // Takes whatever a missed data-available notification left in the cache (see Drain).
  void Poll() override { l_->Drain(r_); }

 private:
  fdds::Subscriber* sub_;
  fdds::DataReader* r_;
  std::unique_ptr<ReaderListener> l_;
};

// Fast DDS's Discovery Server: a client sends its discovery to both servers (each a participant
// of a known GUID prefix, Fast DDS's default for server ids 0 and 1, listening on the server host);
// a server takes the other as its own server, so the two hold the same picture.
constexpr uint32_t kServerSyncPeriodMs = 100;
void ServerDiscovery(const TransportOptions& o, fdds::DomainParticipantQos& pq) {
  auto& d = pq.wire_protocol().builtin.discovery_config;
  auto locator = [&](int server) {
    frtps::Locator_t loc;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, o.discovery.server_host);
    loc.port = static_cast<uint32_t>(DiscoveryServerPort(o.domain_id, server));
    return loc;
  };
  for (int server = 0; server < kDiscoveryServers; ++server) {
    if (server == o.discovery.server_id) continue;
    eprosima::fastdds::rtps::RemoteServerAttributes r;
    if (!eprosima::fastdds::rtps::get_server_client_default_guidPrefix(server, r.guidPrefix))
      throw TransportError("Fast DDS: no GUID prefix for discovery server " + std::to_string(server));
    r.metatrafficUnicastLocatorList.push_back(locator(server));
    d.m_DiscoveryServers.push_back(r);
  }
  // How often a participant pings a server it has not yet synchronised with (450 ms by default):
  // the first ping goes when the server may not be up yet, and the start-up waits for the next.
  d.discoveryServer_client_syncperiod = eprosima::fastrtps::Duration_t(0, kServerSyncPeriodMs * 1000000u);
  if (o.discovery.server_id < 0) {
    d.discoveryProtocol = frtps::DiscoveryProtocol_t::CLIENT;
    return;
  }
  d.discoveryProtocol = frtps::DiscoveryProtocol_t::SERVER;
  eprosima::fastdds::rtps::get_server_client_default_guidPrefix(o.discovery.server_id, pq.wire_protocol().prefix);
  pq.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(locator(o.discovery.server_id));
}

class FastBackend : public Backend {
 public:
  explicit FastBackend(const TransportOptions& o) : o_(o) {
    fdds::DomainParticipantQos pq;
    pq.name(o.name);
    pq.transport().use_builtin_transports = false;  // no SHM: it leaves files behind when killed
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->sendBufferSize = kSocketBufferBytes;
    udp->receiveBufferSize = kSocketBufferBytes;
    udp->maxInitialPeersRange = 120;  // unicast discovery probes this many participant ids per peer
    const std::vector<std::string> ifs = o.interfaces.empty() ? std::vector<std::string>{"127.0.0.1"} : o.interfaces;
    for (const auto& i : ifs) udp->interfaceWhiteList.push_back(i);
    pq.transport().user_transports.push_back(udp);
    if (o.discovery.mode == Discovery::kServer || o.discovery.server_id >= 0) {
      ServerDiscovery(o, pq);
    } else {
      const std::vector<std::string> peers =
          o.peers.empty() && o.interfaces.empty() ? std::vector<std::string>{"127.0.0.1"} : o.peers;
      for (const auto& p : peers) {
        frtps::Locator_t loc;
        eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, p);
        pq.wire_protocol().builtin.initialPeersList.push_back(loc);
      }
    }
    if (o.security.enabled()) {
      auto& props = pq.properties().properties();
      const SecurityOptions& sec = o.security;
      auto file = [](const std::string& p) { return "file://" + p; };  // Fast DDS 2.9 reads file://PATH only
      props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
      props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file(sec.IdentityCa()));
      props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(sec.Certificate()));
      props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file(sec.PrivateKey()));
      props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
      props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", file(sec.PermissionsCa()));
      props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file(sec.Governance()));
      props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file(sec.Permissions()));
      props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
    }
    listener_ = std::make_unique<ParticipantListener>();
    fdds::StatusMask mask = fdds::StatusMask::none();
    p_ = fdds::DomainParticipantFactory::get_instance()->create_participant(o.domain_id, pq, listener_.get(), mask);
    if (!p_) throw TransportError("Fast DDS: cannot create a participant on domain " + std::to_string(o.domain_id));
    pub_ = p_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    sub_ = p_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (!pub_ || !sub_) throw TransportError("Fast DDS: cannot create publisher/subscriber");
  }

  ~FastBackend() override {
    p_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(p_);
  }

  fdds::Topic* TopicFor(wire::TopicKind k) {
    std::lock_guard<std::mutex> g(m_);
    auto it = topics_.find(k);
    if (it != topics_.end()) return it->second;
    fdds::TypeSupport ts = Ops(o_.naming, k).make_type();
    ts.register_type(p_);
    fdds::Topic* t = p_->create_topic(o_.TopicOf(k), ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (!t) throw TransportError("Fast DDS: cannot create topic " + o_.TopicOf(k));
    topics_[k] = t;
    return t;
  }

  fdds::Topic* StdTopicFor(wire::StdKind k, const std::string& name) {
    std::lock_guard<std::mutex> g(m_);
    auto it = std_topics_.find(name);
    if (it != std_topics_.end()) return it->second;
    fdds::TypeSupport ts = StdOps(k).make_type();
    ts.register_type(p_);
    fdds::Topic* t = p_->create_topic(name, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (!t) throw TransportError("Fast DDS: cannot create topic " + name + " of type " + ts.get_type_name());
    std_topics_[name] = t;
    return t;
  }

  // The publisher (subscriber) of a set of partitions, created once per set (the partition is a
  // publisher and subscriber QoS; DDS Security checks a writer's against its grant).
  template <class Entity, class Qos, class Make>
  Entity* ForPartitions(std::map<std::vector<std::string>, Entity*>& cache, Entity* deflt,
                        const std::vector<std::string>& parts, Qos q, Make make, const char* what) {
    std::lock_guard<std::mutex> g(m_);
    if (parts.empty()) return deflt;
    Entity*& e = cache[parts];
    if (!e) {
      for (const auto& n : parts) q.partition().push_back(n.c_str());
      e = make(q);
      if (!e) throw TransportError(std::string("Fast DDS: cannot create a ") + what + InPartitions(parts));
    }
    return e;
  }
  fdds::Publisher* PublisherFor(const std::vector<std::string>& parts) {
    return ForPartitions(
        pubs_, pub_, parts, fdds::PUBLISHER_QOS_DEFAULT,
        [&](const fdds::PublisherQos& q) { return p_->create_publisher(q); }, "publisher");
  }
  fdds::Subscriber* SubscriberFor(const std::vector<std::string>& parts) {
    return ForPartitions(
        subs_, sub_, parts, fdds::SUBSCRIBER_QOS_DEFAULT,
        [&](const fdds::SubscriberQos& q) { return p_->create_subscriber(q); }, "subscriber");
  }

  std::unique_ptr<WriterImpl> CreateWriter(wire::TopicKind k, const std::vector<std::string>& partitions,
                                           std::function<void()> on_match) override {
    const TopicQos t = o_.naming == Naming::kRos2 ? KeylessQos(QosFor(k), true) : QosFor(k);
    fdds::Publisher* pub = PublisherFor(partitions);
    fdds::DataWriterQos q = pub->get_default_datawriter_qos();
    ApplyCommon(t, q);
    q.representation().m_value.clear();
    q.representation().m_value.push_back(fdds::XCDR_DATA_REPRESENTATION);
    const int hb_ms = t.large ? kHeartbeatPeriodMs : kSmallHeartbeatPeriodMs;
    q.reliable_writer_qos().times.heartbeatPeriod =
        eprosima::fastrtps::Duration_t(0, static_cast<uint32_t>(hb_ms) * 1000000u);
    if (t.large) q.publish_mode().kind = fdds::ASYNCHRONOUS_PUBLISH_MODE;
    SetRos2UserData(k, q);
    auto l = std::make_unique<WriterListener>(std::move(on_match));
    fdds::DataWriter* w = pub->create_datawriter(TopicFor(k), q, l.get(), fdds::StatusMask::publication_matched());
    if (!w) throw TransportError("Fast DDS: cannot create writer on " + o_.TopicOf(k) + InPartitions(partitions));
    listener_->Register(w->guid(), partitions);  // its own readers' samples from it find it too
    return std::make_unique<FastWriter>(pub, w, std::move(l), Ops(o_.naming, k));
  }

  std::unique_ptr<ReaderImpl> CreateReader(wire::TopicKind k, const std::vector<std::string>& partitions,
                                           SampleCallback on_sample, std::function<void()> on_match,
                                           bool best_effort) override {
    const TopicQos q0 = ReaderQos(best_effort ? WatcherQosFor(k) : QosFor(k));
    const TopicQos t = o_.naming == Naming::kRos2 ? KeylessQos(q0, false) : q0;
    fdds::Subscriber* sub = SubscriberFor(partitions);
    fdds::DataReaderQos q = sub->get_default_datareader_qos();
    ApplyCommon(t, q);
    q.type_consistency().representation.m_value.clear();
    q.type_consistency().representation.m_value.push_back(fdds::XCDR_DATA_REPRESENTATION);
    SetRos2UserData(k, q);
    auto l = std::make_unique<ReaderListener>(Ops(o_.naming, k), std::move(on_sample), std::move(on_match),
                                              SenderNamed(k) ? listener_.get() : nullptr);
    fdds::DataReader* r = sub->create_datareader(
        TopicFor(k), q, l.get(), fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched());
    if (!r) throw TransportError("Fast DDS: cannot create reader on " + o_.TopicOf(k) + InPartitions(partitions));
    return std::make_unique<FastReader>(sub, r, std::move(l));
  }

  std::unique_ptr<WriterImpl> CreateStdWriter(wire::StdKind k, const std::string& topic, bool latched,
                                              std::function<void()> on_match) override {
    const TopicQos t = StdQos(true, latched);
    fdds::DataWriterQos q = pub_->get_default_datawriter_qos();
    ApplyCommon(t, q);
    q.representation().m_value.clear();
    q.representation().m_value.push_back(fdds::XCDR_DATA_REPRESENTATION);
    auto l = std::make_unique<WriterListener>(std::move(on_match));
    fdds::DataWriter* w =
        pub_->create_datawriter(StdTopicFor(k, topic), q, l.get(), fdds::StatusMask::publication_matched());
    if (!w) throw TransportError("Fast DDS: cannot create writer on " + topic);
    return std::make_unique<FastWriter>(pub_, w, std::move(l), StdOps(k));
  }

  std::unique_ptr<ReaderImpl> CreateStdReader(wire::StdKind k, const std::string& topic, SampleCallback on_sample,
                                              std::function<void()> on_match) override {
    const TopicQos t = StdQos(false, false);
    fdds::DataReaderQos q = sub_->get_default_datareader_qos();
    ApplyCommon(t, q);
    q.type_consistency().representation.m_value.clear();
    q.type_consistency().representation.m_value.push_back(fdds::XCDR_DATA_REPRESENTATION);
    auto l = std::make_unique<ReaderListener>(StdOps(k), std::move(on_sample), std::move(on_match), nullptr);
    fdds::DataReader* r =
        sub_->create_datareader(StdTopicFor(k, topic), q, l.get(),
                                fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched());
    if (!r) throw TransportError("Fast DDS: cannot create reader on " + topic);
    return std::make_unique<FastReader>(sub_, r, std::move(l));
  }

  std::vector<DiscoveredTopic> Topics() override { return listener_->Topics(); }

 private:
  // ROS 2 naming: the type hash ROS 2 tools read from an endpoint's USER_DATA (qos.hpp).
  template <class Q>
  void SetRos2UserData(wire::TopicKind k, Q& q) const {
    if (o_.naming != Naming::kRos2) return;
    const std::string u = Ros2UserData(k);
    q.user_data().setValue(std::vector<eprosima::fastrtps::rtps::octet>(u.begin(), u.end()));
  }
  const TransportOptions o_;
  std::unique_ptr<ParticipantListener> listener_;
  fdds::DomainParticipant* p_ = nullptr;
  fdds::Publisher* pub_ = nullptr;
  fdds::Subscriber* sub_ = nullptr;
  std::mutex m_;
  std::map<wire::TopicKind, fdds::Topic*> topics_;
  std::map<std::string, fdds::Topic*> std_topics_;
  std::map<std::vector<std::string>, fdds::Publisher*> pubs_;
  std::map<std::vector<std::string>, fdds::Subscriber*> subs_;
};

}  // namespace

std::unique_ptr<Backend> MakeFastBackend(const TransportOptions& o) { return std::make_unique<FastBackend>(o); }

}  // namespace coplan
