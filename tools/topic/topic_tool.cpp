#include "topic_tool.hpp"

#include <atomic>
#include <csignal>
#include <iostream>
#include <thread>
#include <type_traits>

#include "coplan/json_codec.hpp"
#include "coplan/mission_tap.hpp"

namespace coplan {
namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

wire::TopicKind Kind(const std::string& t) {
  wire::TopicKind k;
  if (!wire::ParseTopic(t, &k)) {
    std::string known;
    for (int i = 0; i < wire::kTopicKinds; ++i)
      known += std::string(i ? ", " : "") + wire::TopicName(static_cast<wire::TopicKind>(i));
    throw InputError("unknown topic '" + t + "' (known: " + known + ")");
  }
  return k;
}

template <class T>
std::vector<std::string> RobotPartition(const T& s) {
  return SenderPartition(s.agent_id, wire::Traits<T>::topic);
}

}  // namespace

std::vector<std::string> SenderPartition(int agent, const char* topic) {
  if (agent < 0) throw InputError(std::string(topic) + " agent " + std::to_string(agent) + ": not an agent id (>= 0)");
  return {AgentPartition(agent)};
}

std::vector<std::string> WritePartitions(const wire::SensorReading& s) { return RobotPartition(s); }
std::vector<std::string> WritePartitions(const wire::Pose& s) { return RobotPartition(s); }
std::vector<std::string> WritePartitions(const wire::MotionGoal& s) { return RobotPartition(s); }
std::vector<std::string> WritePartitions(const wire::Waypoint& w) {
  if (w.formation_id < 0 || w.formation_id >= kMaxFormations)
    throw InputError("Waypoint formation_id " + std::to_string(w.formation_id) + ": not in 0.." +
                     std::to_string(kMaxFormations - 1));
  return {FormationPartition(w.formation_id)};
}

namespace {

template <class T>
int Echo(Participant& p, const TopicArgs& a) {
  auto reader = p.CreateReader<T>(nullptr, ReadPartitionsOf(wire::Traits<T>::kind));
  const auto start = std::chrono::steady_clock::now();
  int n = 0;
  while (!g_stop && (a.count == 0 || n < a.count)) {
    T s;
    if (reader->Take(&s, std::chrono::milliseconds(100))) {
      std::cout << ToJson(s) << std::endl;
      ++n;
      continue;
    }
    if (a.timeout_s > 0 && std::chrono::steady_clock::now() - start > std::chrono::duration<double>(a.timeout_s)) {
      std::cerr << "coplan-topic: timed out after " << n << " sample(s)\n";
      return kExitRuntime;
    }
  }
  return kExitOk;
}

// The sample of topic T given as JSON; InputError (exit 2) naming the topic and key if it does not fit.
template <class T>
T ParseSample(const std::string& json) {
  try {
    return FromJson<T>(json);
  } catch (const JsonError& e) {
    throw InputError(std::string("sample does not fit ") + wire::Traits<T>::topic + ": " + e.what());
  }
}

bool IsBuiltin(const DiscoveredTopic& t) { return t.topic.rfind("DCPS", 0) == 0; }

template <class T>
int Pub(Participant& p, const TopicArgs& a, const T& s) {
  auto writer = p.CreateWriter<T>(WritePartitions(s));
  const auto timeout = std::chrono::milliseconds(static_cast<int>(1000 * (a.timeout_s > 0 ? a.timeout_s : 10)));
  if (a.wait_readers > 0 && !writer->WaitForMatched(a.wait_readers, timeout)) {
    std::cerr << "coplan-topic: no reader matched within the timeout; publishing anyway (transient-local)\n";
  }
  if (!writer->Write(s)) throw std::runtime_error("write failed");
  // Wait for acknowledgements while readers remain, at most kAckWait: a reader that got the sample
  // and left at once may never ack, and the writer only notices when its lease (10 s) ends.
  constexpr std::chrono::milliseconds kAckWait{2000};
  const auto end = std::chrono::steady_clock::now() + std::min(timeout, kAckWait);
  while (writer->Matched() > 0 && !writer->WaitForAcks(std::chrono::milliseconds(100))) {
    if (std::chrono::steady_clock::now() > end) {
      std::cerr << "coplan-topic: not every reader acknowledged within 2 s (a reader may have left)\n";
      break;
    }
  }
  return kExitOk;
}

}  // namespace

int TopicEcho(const TopicArgs& a) {
  const wire::TopicKind k = Kind(a.topic);
  Participant p(ToTransportOptions(a.transport, "coplan-topic"));
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  return wire::VisitKind(k, [&](auto tag) { return Echo<decltype(tag)>(p, a); });
}

int TopicPub(const TopicArgs& a) {
  const wire::TopicKind k = Kind(a.topic);
  return wire::VisitKind(k, [&](auto tag) {
    using T = decltype(tag);
    const T sample = ParseSample<T>(a.json);  // validated before touching the network
    WritePartitions(sample);
    Participant p(ToTransportOptions(a.transport, "coplan-topic"));
    return Pub<T>(p, a, sample);
  });
}

int TopicList(const TopicArgs& a) {
  Participant p(ToTransportOptions(a.transport, "coplan-topic"));
  std::signal(SIGINT, OnSignal);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.duration_s);
  while (!g_stop && std::chrono::steady_clock::now() < end) {
    int n = 0;
    for (const auto& t : p.Topics()) n += !IsBuiltin(t);
    if (a.expect > 0 && n >= a.expect) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // discovery poll period
  }
  for (const auto& t : p.Topics())
    if (!IsBuiltin(t)) std::cout << t.topic << "\t" << t.type << "\n";  // builtin topics left out
  return kExitOk;
}

}  // namespace coplan
