#include "coplan/qos.hpp"

#include <cctype>
#include <cstring>

#include "coplan/ros2_std.hpp"

namespace coplan {

namespace {
constexpr int kMeasurementReaderDepth = 4096;  // > the flood's 2,500 per agent
}  // namespace

const TopicQos& QosFor(wire::TopicKind k) {
  // Every topic is reliable and transient-local: a reader that matches a writer while a burst is
  // in flight still gets the whole burst (a volatile Cyclone reader that syncs on the writer's
  // first heartbeat drops what was sent between match and that heartbeat: measured 6 of 10
  // Fast->Cyclone runs losing part of a 32-sample burst), and a late or restarted process gets
  // the latest sample of every instance.
  //
  // Except ConsensusMsg: best effort and volatile. Each agent writes 3 L samples a step in
  // bursts to every other agent, and Fast DDS 2.9.1's reliability machinery collapsed under that
  // load: measured with gdb on stalled lockstep runs (3 runs at once on 2 cores, 2 in 13 and 1 in
  // 24 stalled for 140 s or more, no UDP datagram dropped), an agent's reader spent minutes in
  // StatefulReader::processGapMsg walking GAPs of thousands of sequence numbers one at a time
  // under the reader lock, its consensus messages queued behind. Consensus messages are only
  // useful within their exchange, and the agents resend their last two while they wait
  // (ConsensusLink::Resend), which repairs a loss without any reliability protocol.
  //
  // The robot stack's topics: a SensorReading is reliable (a lost one costs its agent
  // a step) and volatile (an old reading is stale to a late agent anyway); a Pose best effort and
  // volatile (20 a second: a lost one is replaced by the next); a MotionGoal reliable and
  // transient-local, depth 1 (a restarted robot controller gets the latest goal).
  //
  // Measurement keeps 16 samples per agent (the step window's `behind`): a replicated agent's
  // reading lost on a link is repaired by the reliability protocol for as long as a late reading
  // still counts (ReplicaLink::kWindow). Its readers keep 4096 per agent until taken: a flood in an
  // agent's instance (10,000 readings from a participant writing in the agents' partitions, which
  // needs no identity without security: Flood.*) arrives faster than a reader's listener refuses
  // it, and with 16 a genuine reading not yet taken was replaced by the flood's (seen once in 4
  // runs of Flood.*fast_plain under a 2-core suite: the trace moved at the flood's step).
  //
  // ReplicaDigest: reliable, transient-local, depth 1: each carries the sender's whole window of
  // steps, so a newer one replaces an older one unread (and a late agent gets every agent's
  // latest); one a step per agent is little load. ReplicaHistory: the same, large (a mission's
  // readings: 40 bytes each, 370 KB for team16's whole mission).
  //
  // Writer instances (what a keyless topic's writer keeps, KeylessQos): one but for the fusion's
  // CenterEstimate and the mapper's Parameters and MapProbe (one per formation) and a planner's
  // Waypoint (one per agent of its formation); bounded here by kMaxFormations.
  //                      reliable transient depth instances per-inst large writer-instances
  static const TopicQos table[wire::kTopicKinds] = {
      /* Measurement    */ {true, true, 16, 128, 16, false, 1, kMeasurementReaderDepth},
      /* AgentStatus    */ {true, true, 1, 128, 1, false, 1},
      /* CenterEstimate */ {true, true, 8, 128, 8, false, kMaxFormations},
      /* Parameters     */ {true, true, 1, 128, 1, false, kMaxFormations},
      /* MapProbe       */ {true, true, 8, 128, 8, false, kMaxFormations},
      /* FieldMap       */ {true, true, 2, 32, 2, true, 1},
      /* Waypoint       */ {true, true, 8, 128, 8, false, kMaxFormations},
      /* ConsensusMsg   */ {false, false, 32, 128, 32, false, 1},
      /* SensorReading  */ {true, false, 8, 128, 8, false, 1},
      /* Pose           */ {false, false, 4, 128, 4, false, 1},
      /* MotionGoal     */ {true, true, 1, 128, 1, false, 1},
      /* ReplicaDigest  */ {true, true, 1, 128, 1, false, 1},
      /* ReplicaHistory */ {true, true, 1, 128, 1, true, 1},
  };
  return table[static_cast<int>(k)];
}

std::string FormationPartition(int formation) { return "coplan.formation." + std::to_string(formation); }

std::vector<std::string> AllFormationPartitions() {
  std::vector<std::string> all;
  for (int f = 0; f < kMaxFormations; ++f) all.push_back(FormationPartition(f));
  return all;
}

std::string AgentPartition(int agent) { return "coplan.agent." + std::to_string(agent); }

std::vector<std::string> ListedAgentPartitions() {
  std::vector<std::string> all;
  for (int a = 0; a < kMaxListedAgents; ++a) all.push_back(AgentPartition(a));
  return all;
}

bool SenderNamed(wire::TopicKind k) {
  return wire::VisitKind(k, [](auto tag) { return wire::NamesSender<decltype(tag)>::value; });
}

std::vector<std::string> AgentPartitions(int agents) {
  std::vector<std::string> all;
  for (int a = 0; a < agents; ++a) all.push_back(AgentPartition(a));
  return all;
}

std::vector<std::string> AgentPartitionsOf(const std::vector<int>& agents) {
  std::vector<std::string> all;
  for (int a : agents) all.push_back(AgentPartition(a));
  return all;
}

std::string WhyNotFromSender(int sender, const std::vector<std::string>& writer_partitions, int trusted_relayer) {
  const std::string own = AgentPartition(sender);
  const std::string relay = trusted_relayer >= 0 ? AgentPartition(trusted_relayer) : std::string();
  for (const auto& p : writer_partitions)
    if (p == own || p == relay) return "";
  return "writer: agent " + std::to_string(sender) + "'s sample from a writer" +
         (writer_partitions.empty() ? std::string(" in the default partition") : InPartitions(writer_partitions)) +
         ", not in " + own + (relay.empty() ? "" : " nor its relayer's " + relay);
}

std::string InPartitions(const std::vector<std::string>& partitions) {
  if (partitions.empty()) return "";
  std::string s = " in partition " + partitions.front();
  if (partitions.size() > 1) s += " (and " + std::to_string(partitions.size() - 1) + " more)";
  return s;
}

bool ParseNaming(const std::string& s, Naming* n) {
  if (s == "coplan") *n = Naming::kCoplan;
  else if (s == "ros2") *n = Naming::kRos2;
  else return false;
  return true;
}

std::string Ros2NamespaceProblem(const std::string& ns) {
  const std::string why = ns.empty() ? "" : wire::Ros2NameProblem(ns);
  return why.empty() ? "" : "namespace '" + ns + "': " + why;
}

namespace {
// "FieldMap" -> "field_map".
std::string Snake(const std::string& type) {
  std::string s;
  for (char c : type) {
    if (std::isupper(static_cast<unsigned char>(c))) {
      if (!s.empty()) s += '_';
      s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else {
      s += c;
    }
  }
  return s;
}
}  // namespace

std::string Ros2TopicName(wire::TopicKind k, const std::string& ns) {
  const std::string type = wire::TopicName(k) + std::strlen("coplan/");
  return "rt/" + (ns.empty() ? std::string() : ns + "/") + "coplan/" + Snake(type);
}

std::string Ros2TypeName(wire::TopicKind k) {
  return "coplan_msgs::msg::dds_::" + std::string(wire::TopicName(k) + std::strlen("coplan/")) + "_";
}

std::string Ros2UserData(wire::TopicKind k) {
  struct Row {
    const char* type;
    const char* hash;
  };
  static const Row rows[] = {
#include "coplan_msgs_type_hash.inc"
  };
  const std::string type = wire::TopicName(k) + std::strlen("coplan/");
  for (const Row& r : rows)
    if (type == r.type) return std::string("typehash=") + r.hash + ";";
  return "";  // a kind without a message in coplan_msgs: Ros2.MsgFilesAreMadeFromTheIdl fails first
}

TopicQos KeylessQos(const TopicQos& q, bool writer) {
  TopicQos t = q;
  t.depth = q.depth * (writer ? q.writer_instances : q.max_instances);
  t.max_instances = 1;
  t.max_samples_per_instance = t.depth;
  return t;
}

TopicQos StdQos(bool writer, bool latched) {
  TopicQos q;
  q.reliable = writer;
  q.transient_local = latched;
  q.depth = latched ? 1 : 10;
  q.max_instances = 1;
  q.max_samples_per_instance = q.depth;
  q.large = latched;
  return q;
}

std::vector<std::string> WithDefaultPartition(const std::vector<std::string>& partitions, Naming n) {
  if (n != Naming::kRos2 || partitions.empty()) return partitions;
  std::vector<std::string> p = partitions;
  p.push_back("");
  return p;
}

TopicQos ReaderQos(const TopicQos& q) {
  TopicQos r = q;
  if (q.reader_depth > q.depth) r.depth = r.max_samples_per_instance = q.reader_depth;
  return r;
}

TopicQos WatcherQosFor(wire::TopicKind k) {
  TopicQos q = QosFor(k);
  q.reliable = false;
  q.transient_local = false;
  return q;
}

}  // namespace coplan
