// coplan-topic record / play: a mission to an MCAP file and back onto DDS.
#include <chrono>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <type_traits>

#include "coplan/cdr_codec.hpp"
#include "coplan/mcap_log.hpp"
#include "coplan/mission_tap.hpp"

#include "topic_tool.hpp"

namespace coplan {
namespace {

std::set<wire::TopicKind> ParseTopicList(const std::string& list) {
  std::set<wire::TopicKind> out;
  std::stringstream in(list);
  for (std::string t; std::getline(in, t, ',');) {
    wire::TopicKind k;
    if (!wire::ParseTopic(t, &k)) throw InputError("--topics: unknown topic '" + t + "'");
    out.insert(k);
  }
  return out;
}

// Which process wrote a sample: its agent's, formation's or map's id (the topic's key).
template <class T>
int WriterId(const T& s) {
  if constexpr (std::is_same_v<T, wire::ReplicaHistory>) return s.from_agent;
  else if constexpr (std::is_same_v<T, wire::FieldMap>) return s.map_id;
  else if constexpr (std::is_same_v<T, wire::CenterEstimate> || std::is_same_v<T, wire::Parameters> ||
                     std::is_same_v<T, wire::MapProbe>)
    return s.formation_id;
  else return s.agent_id;
}

// The writers of play, one per kind and partition, made as the recording needs them.
class Players {
 public:
  explicit Players(Participant& p) : p_(p) {}
  // The writer of the sample's kind, partition and writer id (made on first use): one writer per
  // agent, formation or map, as the mission had one per process, so that a reader that counts its
  // writers (a lockstep mapper's start-up) finds them all.
  template <class T>
  Writer<T>& Of(const T& sample) {
    const std::vector<std::string> parts = WritePartitions(sample);
    const std::string key = std::string(wire::TopicName(wire::Traits<T>::kind)) + " " +
                            std::to_string(WriterId(sample)) + (parts.empty() ? "" : " in " + parts[0]);
    auto& w = writers_[key];
    if (!w) w = std::make_shared<Holder<T>>(p_.CreateWriter<T>(parts), key);
    return *static_cast<Holder<T>*>(w.get())->w;
  }
  // Waits until every writer has n matched readers; false (naming the first that has not) at timeout.
  bool WaitMatched(int n, std::chrono::milliseconds timeout, std::string* which) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    for (auto& [key, w] : writers_)
      if (!w->WaitMatched(
              n, std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now()))) {
        *which = key;
        return false;
      }
    return true;
  }
  // Waits (up to timeout) until every matched reader acknowledged what was played.
  void Drain(std::chrono::milliseconds timeout) {
    for (auto& [key, w] : writers_) w->WaitForAcks(timeout);
  }

 private:
  struct Base {
    virtual ~Base() = default;
    virtual void WaitForAcks(std::chrono::milliseconds t) = 0;
    virtual bool WaitMatched(int n, std::chrono::milliseconds t) = 0;
  };
  template <class T>
  struct Holder : Base {
    Holder(std::unique_ptr<Writer<T>> writer, std::string k) : w(std::move(writer)), key(std::move(k)) {}
    void WaitForAcks(std::chrono::milliseconds t) override {
      if (w->Matched() > 0) w->WaitForAcks(t);
    }
    bool WaitMatched(int n, std::chrono::milliseconds t) override { return w->WaitForMatched(n, t); }
    std::unique_ptr<Writer<T>> w;
    std::string key;
  };
  Participant& p_;
  std::map<std::string, std::shared_ptr<Base>> writers_;
};

}  // namespace

int TopicRecord(const TopicArgs& a) {
  InstallStopHandler();
  McapLog log(a.file);  // before DDS: a file that cannot be written fails at once
  Participant p(ToTransportOptions(a.transport, "coplan-topic"));
  MissionView view;
  std::mutex m;
  std::map<std::string, long long> counts;
  std::string failure;
  MissionTap tap(
      p,
      [&](wire::TopicKind k, const void* s, int64_t t) {
        std::lock_guard<std::mutex> g(m);
        if (!failure.empty()) return;
        try {
          for (const ViewMessage& v : view.On(k, s, t)) log.Write(v);
          ++counts[wire::TopicName(k)];
        } catch (const std::exception& e) {
          failure = e.what();
        }
      },
      /*reliable=*/true);
  std::cerr << "coplan-topic: recording every topic to " << a.file << std::endl;
  TouchReadyFile(a.ready_file);
  Signal idle;
  const auto limit = a.record_s > 0 ? std::chrono::duration<double>(a.record_s) : std::chrono::hours(24 * 365);
  idle.WaitFor(std::chrono::duration_cast<std::chrono::steady_clock::duration>(limit),
               [] { return StopRequested().load(); });
  tap.Drain(std::chrono::milliseconds(300), std::chrono::seconds(5));  // what the middleware still held
  std::lock_guard<std::mutex> g(m);
  log.Close();
  std::cerr << "coplan-topic: wrote " << a.file << " (" << log.written() << " messages:";
  for (const auto& [topic, n] : counts) std::cerr << " " << topic << " " << n;
  std::cerr << ")" << std::endl;
  if (!failure.empty()) {
    std::cerr << "coplan-topic: recording stopped early: " << failure << "\n";
    return kExitRuntime;
  }
  return kExitOk;
}

// Calls f(kind, plain sample) for every mission message of the recording that decodes, in log-time
// order (with its log time); Foxglove views and topics not in only are skipped and counted.
// InputError naming the file, topic and time when a message does not decode.
template <class F>
long long EachSample(const std::string& file, const std::set<wire::TopicKind>& only, F f) {
  long long skipped = 0;
  ReadMcap(file, [&](const LoggedMessage& m) {
    if (StopRequested().load()) return false;
    wire::TopicKind k;
    if (m.message_encoding != "cdr" || m.topic.empty() || !wire::ParseTopic(m.topic.substr(1), &k) ||
        m.schema_name != wire::TypeName(k) || (!only.empty() && !only.count(k))) {
      ++skipped;
      return true;
    }
    return wire::VisitKind(k, [&](auto tag) {
      using T = decltype(tag);
      T s;
      const std::string why = FromCdr(k, m.data, m.size, &s);
      if (!why.empty())
        throw InputError(file + ": the " + m.topic + " message at log time " + std::to_string(m.log_time_ns) +
                         " ns does not decode: " + why);
      return f(s, m.log_time_ns);
    });
  });
  return skipped;
}

int TopicPlay(const TopicArgs& a) {
  const std::set<wire::TopicKind> only = ParseTopicList(a.topics);
  if (a.rate < 0) throw InputError("--rate " + std::to_string(a.rate) + ": must be >= 0 (0: as fast as possible)");
  InstallStopHandler();
  Participant p(ToTransportOptions(a.transport, "coplan-topic"));
  Players players(p);
  // First pass: every writer the recording needs, so that the readers can match before the first
  // sample goes (what a late reader would miss of a keep-last history).
  EachSample(a.file, only, [&](const auto& s, int64_t) {
    players.Of(s);
    return true;
  });
  const auto timeout = std::chrono::milliseconds(static_cast<int>(1000 * (a.timeout_s > 0 ? a.timeout_s : 10)));
  std::string which;
  if (a.wait_readers > 0 && !players.WaitMatched(a.wait_readers, timeout, &which))
    std::cerr << "coplan-topic: " << which << ": fewer than " << a.wait_readers
              << " reader(s) matched within the timeout; playing anyway\n";
  long long played = 0;
  int64_t first_log = -1;
  const auto start = std::chrono::steady_clock::now();
  const long long skipped = EachSample(a.file, only, [&](const auto& s, int64_t log_ns) {
    if (first_log < 0) first_log = log_ns;
    if (a.rate > 0)  // the recording's own pace, scaled
      std::this_thread::sleep_until(start +
                                    std::chrono::nanoseconds(static_cast<int64_t>((log_ns - first_log) / a.rate)));
    players.Of(s).Write(s);
    ++played;
    return true;
  });
  players.Drain(std::chrono::seconds(5));
  std::cerr << "coplan-topic: played " << played << " message(s) from " << a.file << " (" << skipped
            << " Foxglove view or unselected message(s) skipped)" << std::endl;
  return kExitOk;
}

}  // namespace coplan
