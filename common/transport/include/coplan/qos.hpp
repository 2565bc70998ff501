// The one QoS table: every topic's QoS, applied identically by both vendor backends.
#pragma once
#include <string>
#include <vector>

#include "coplan/messages.hpp"

namespace coplan {

struct TopicQos {
  bool reliable = true;
  bool transient_local = false;  // late joiners get the last sample per instance
  int depth = 8;                 // KEEP_LAST depth per instance
  int max_instances = 128;       // keyed topics: >= 64 agents with headroom
  int max_samples_per_instance = 8;
  bool large = false;        // ~1 MiB samples: asynchronous publishing, short heartbeat
  int writer_instances = 1;  // the most instances one writer writes (a keyless topic's history, KeylessQos)
  int reader_depth = 0;      // > depth: a reader keeps this many per instance (ReaderQos)
};

const TopicQos& QosFor(wire::TopicKind k);
// A reader's QoS of q: its history per instance reader_depth when that is deeper (a burst buffer:
// the samples a reader has not yet taken are not replaced by newer ones of the same instance).
TopicQos ReaderQos(const TopicQos& q);
// A watcher's reader of kind k: best effort and volatile, the rest as QosFor(k).
TopicQos WatcherQosFor(wire::TopicKind k);

// Topic and type names on the wire (--naming; docs/DEPLOYING.md, "ROS 2"):
//  kCoplan: coplan/<Type>, types coplan::msg::<Type>, keyed as idl/coplan.idl says;
//  kRos2: ROS 2's conventions, so that ROS 2 nodes see the mission's topics: rt/[<ns>/]coplan/<type
//  in snake_case>, types coplan_msgs::msg::dds_::<Type>_ (ros2/coplan_msgs, made from the IDL),
//  keyless, XCDR1; every endpoint in a partition also in the default one (a ROS 2 node has none).
enum class Naming { kCoplan, kRos2 };
bool ParseNaming(const std::string& s, Naming* n);
// Empty when ns is a ROS 2 namespace coplan accepts ("" or tokens of [A-Za-z0-9_], each starting
// with a letter or '_', no "__", joined by '/', no leading or trailing '/'); else why not.
std::string Ros2NamespaceProblem(const std::string& ns);
// "rt/coplan/measurement", "rt/<ns>/coplan/field_map", ...
std::string Ros2TopicName(wire::TopicKind k, const std::string& ns);
// The ROS 2 type's DDS name: "coplan_msgs::msg::dds_::Measurement_".
std::string Ros2TypeName(wire::TopicKind k);
// What a ROS 2 endpoint (Iron on) announces of its type in USER_DATA: "typehash=RIHS01_<hex>;",
// the hash of ros2/coplan_msgs's message (tools/ros2_msgs.py --type-hashes). Without it ROS 2
// matches but its tools show the type hash as invalid.
std::string Ros2UserData(wire::TopicKind k);
// The QoS of kind k on a keyless topic (kRos2): one instance, so the history a keyed topic keeps
// per instance is kept for all: depth x the instances one writer writes (writer) or x the topic's
// instances (reader: nothing is overwritten before it is taken).
TopicQos KeylessQos(const TopicQos& q, bool writer);
// The ROS 2 standard messages' QoS (ros2_std.hpp): ROS 2's defaults (keep last 10, volatile) with
// a writer reliable (it matches reliable and best-effort subscribers) and a reader best effort (it
// matches reliable and best-effort publishers: many robots publish odometry best effort);
// latched: reliable, transient-local, depth 1 (a map, as ROS 2 map publishers do).
TopicQos StdQos(bool writer, bool latched);

// Partitions. A Waypoint travels in its formation's partition only: the planner of formation F
// writes in FormationPartition(F), F's agents read there, so a planner cannot address another
// formation's agents, and under DDS Security each planner is granted its own partition only
// (deploy/security/make-pki.sh). The kinds that name their sender travel in the sender's agent
// partition (SenderNamed, below). Every other topic uses the default partition.
constexpr int kMaxFormations = 64;              // the scenario refuses more (coplan-topic reads all of them)
std::string FormationPartition(int formation);  // "coplan.formation.F"
// Every formation's partition (a reader of all formations' waypoints, as coplan-topic's).
std::vector<std::string> AllFormationPartitions();
// The robot stack's topics (SensorReading, Pose, MotionGoal) travel in their agent's partition:
// agent A and its robot talk in AgentPartition(A) only, so under DDS Security (make-pki.sh) an
// agent's identity can steer its own robot only, and a robot's write only its own agent's pose.
std::string AgentPartition(int agent);  // "coplan.agent.A"
// The partitions of agents 0..kMaxListedAgents-1 (what coplan-topic reads the robot topics in).
constexpr int kMaxListedAgents = 64;
std::vector<std::string> ListedAgentPartitions();
// The kinds whose samples name their sender (wire::NamesSender: Measurement, AgentStatus,
// ConsensusMsg, ReplicaDigest, ReplicaHistory) travel in the sender's AgentPartition: agent A
// writes them in coplan.agent.A, their readers read every agent's partition, and a sample naming
// agent B is admitted only from a writer in coplan.agent.B (or, relayed, from the writers of the
// one agent a replica trusts to relay: its reference). Under DDS Security each agent is granted
// its own partition only (make-pki.sh), so an agent's identity cannot write another's reading.
bool SenderNamed(wire::TopicKind k);
std::vector<std::string> AgentPartitions(int agents);  // agents 0..agents-1
// The partitions of these agents (a formation's: what its fusion, planner and agents read, so a
// team's per-agent topics match within formations, not across the whole team).
std::vector<std::string> AgentPartitionsOf(const std::vector<int>& agents);
// Empty when a writer in `writer_partitions` may have written a sample naming `sender`; else why
// not ("writer ...": the refusal's reason is "writer"). trusted_relayer: -1 for none.
std::string WhyNotFromSender(int sender, const std::vector<std::string>& writer_partitions, int trusted_relayer);
// " in partition NAME" (the first, and how many more) for an endpoint's error message; "" for none.
std::string InPartitions(const std::vector<std::string>& partitions);
// kRos2: a partitioned endpoint's partitions with the default partition ("") added, so that ROS 2
// nodes (no partition) read what it writes and write what it reads; unchanged for kCoplan.
std::vector<std::string> WithDefaultPartition(const std::vector<std::string>& partitions, Naming n);

// Shared transport sizing for both vendors.
constexpr int kSocketBufferBytes = 8 * 1024 * 1024;  // asked for; the OS may cap (net.core.rmem_max)
constexpr int kHeartbeatPeriodMs = 100;              // reliable writers of large samples (maps)
constexpr int kSmallHeartbeatPeriodMs = 10;          // other reliable writers: a lost datagram is repaired
                                                     // within a realtime step (50 ms at rate 20)

}  // namespace coplan
