// Interop matrix: every IDL type, all four vendor directions, field-by-field equality; keyed
// types with 32 live instances; a 512x512 FieldMap (1 MiB) delivered intact 20 times in a row.
// Each test process runs in its own network namespace (netns_run.sh), loopback only.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>

#include "coplan/json_codec.hpp"
#include "coplan/transport.hpp"

#include "dds_test_util.hpp"

namespace coplan {
namespace {

using namespace std::chrono_literals;
using coplan::testing::MakeSample;
using coplan::testing::SetKey;

// Generous: discovery on a loaded 2-core CI machine. Waits end as soon as the event happens.
constexpr auto kMatchTimeout = 20000ms;
constexpr auto kSampleTimeout = 20000ms;

struct Direction {
  Vendor writer, reader;
};
void PrintTo(const Direction& d, std::ostream* os) { *os << VendorName(d.writer) << "->" << VendorName(d.reader); }

std::string Name(const ::testing::TestParamInfo<Direction>& i) {
  return std::string(VendorName(i.param.writer)) + "_to_" + VendorName(i.param.reader);
}

TransportOptions Opt(Vendor v, int domain) {
  TransportOptions o;
  o.vendor = v;
  o.domain_id = domain;
  o.name = std::string("interop-") + VendorName(v);
  return o;
}

class Interop : public ::testing::TestWithParam<Direction> {};

template <class T>
void RoundTrip(const Direction& d, int domain) {
  Participant pw(Opt(d.writer, domain)), pr(Opt(d.reader, domain));
  // 32 live instances (keys 0..31), each sample different.
  constexpr int kInstances = 32;
  auto reader = pr.CreateReader<T>();
  // The kinds that name their sender travel in its partition (qos.hpp): one writer in the 32
  // senders' (the reader sets no mission bounds, so it checks no sender).
  auto writer =
      pw.CreateWriter<T>(SenderNamed(wire::Traits<T>::kind) ? AgentPartitions(kInstances) : std::vector<std::string>{});
  ASSERT_TRUE(writer->WaitForMatched(1, kMatchTimeout)) << "writer never matched";
  ASSERT_TRUE(reader->WaitForMatched(1, kMatchTimeout)) << "reader never matched";
  std::vector<T> sent;
  for (int k = 0; k < kInstances; ++k) {
    T s = MakeSample<T>(1000 + k);
    SetKey(s, k);
    sent.push_back(s);
    ASSERT_TRUE(writer->Write(s));
  }
  std::vector<bool> got(kInstances, false);
  int received = 0;
  // Match a sample to the one sent; false if it differs from every sent one.
  auto accept = [&](const T& r, bool duplicates_allowed) {
    int key = -1;
    for (int k = 0; k < kInstances; ++k)
      if (sent[k] == r) key = k;
    EXPECT_GE(key, 0) << "received a sample that differs from every sent one: " << ToJson(r);
    if (key < 0) return false;
    if (!duplicates_allowed) {
      EXPECT_FALSE(got[key]) << "duplicate";
    }
    if (!got[key]) ++received;
    got[key] = true;
    return true;
  };
  if (QosFor(wire::Traits<T>::kind).reliable) {
    for (int n = 0; n < kInstances; ++n) {
      T r;
      ASSERT_TRUE(reader->Take(&r, kSampleTimeout)) << "only " << n << " of " << kInstances << " samples arrived";
      ASSERT_TRUE(accept(r, false));
    }
    return;
  }
  // Best effort (ConsensusMsg, Pose): a datagram may be lost under load (CI measured 30 of 32 once),
  // and the application repairs a loss by resending (ConsensusLink::Resend). Do as it does:
  // resend what has not arrived, in rounds, until everything has or the sample timeout ends.
  // A resent sample may arrive twice; each must still equal what was sent.
  constexpr auto kResendEvery = 200ms;  // 10x the agents' resend period (20 ms): well above a loopback round trip
  const auto deadline = std::chrono::steady_clock::now() + kSampleTimeout;
  while (received < kInstances && std::chrono::steady_clock::now() < deadline) {
    T r;
    if (reader->Take(&r, kResendEvery)) {
      ASSERT_TRUE(accept(r, true));
      continue;
    }
    for (int k = 0; k < kInstances; ++k) {
      if (!got[k]) {
        ASSERT_TRUE(writer->Write(sent[k]));
      }
    }
  }
  EXPECT_EQ(received, kInstances) << "only " << received << " of " << kInstances << " samples arrived with resends";
}

// One test per wire type, from the type list; each type on its own domain (11 + its kind).
#define COPLAN_INTEROP_TEST(Type) \
  TEST_P(Interop, Type) { RoundTrip<wire::Type>(GetParam(), 11 + static_cast<int>(wire::Traits<wire::Type>::kind)); }
COPLAN_ALL_TYPES(COPLAN_INTEROP_TEST)
#undef COPLAN_INTEROP_TEST

TEST_P(Interop, LargeFieldMapTwentyInARow) {
  const Direction d = GetParam();
  Participant pw(Opt(d.writer, 11 + wire::kTopicKinds)),
      pr(Opt(d.reader, 11 + wire::kTopicKinds));  // after the per-type domains
  auto reader = pr.CreateReader<wire::FieldMap>();
  auto writer = pw.CreateWriter<wire::FieldMap>();
  ASSERT_TRUE(writer->WaitForMatched(1, kMatchTimeout));
  ASSERT_TRUE(reader->WaitForMatched(1, kMatchTimeout));
  constexpr int kN = 512, kMaps = 20;
  for (int m = 0; m < kMaps; ++m) {
    wire::FieldMap map;
    map.map_id = 0;
    map.step = m;
    map.nx = map.ny = kN;
    map.dx_m = map.dy_m = 3.5 / (kN - 1);
    map.units = "ppm";
    map.values.resize(static_cast<size_t>(kN) * kN);
    for (size_t i = 0; i < map.values.size(); ++i) map.values[i] = static_cast<float>((i * 2654435761u + m) % 10007);
    ASSERT_TRUE(writer->Write(map));
    // Keep-last depth 2: wait for each map before the next, so none is replaced in the cache.
    wire::FieldMap got;
    ASSERT_TRUE(reader->Take(&got, kSampleTimeout)) << "map " << m << " did not arrive";
    ASSERT_EQ(got.values.size(), map.values.size());
    EXPECT_TRUE(got == map) << "map " << m << " corrupted";
  }
}

INSTANTIATE_TEST_SUITE_P(AllDirections, Interop,
                         ::testing::Values(Direction{Vendor::kFast, Vendor::kFast},
                                           Direction{Vendor::kCyclone, Vendor::kCyclone},
                                           Direction{Vendor::kFast, Vendor::kCyclone},
                                           Direction{Vendor::kCyclone, Vendor::kFast}),
                         Name);

// A participant given the mission's bounds hands its readers only admissible samples and
// counts the others (a foreign or malformed sample never reaches a role's code).
TEST_P(Interop, InboundBoundsRefuseForeignSamples) {
  const Direction d = GetParam();
  const int domain = 30 + static_cast<int>(d.writer) * 2 + static_cast<int>(d.reader);
  Participant pw(Opt(d.writer, domain)), pr(Opt(d.reader, domain));
  InboundBounds b;
  b.agents = 4;
  b.formations = 1;
  b.steps = 10;
  b.terms = 1;
  pr.SetInbound(b);
  auto reader = pr.CreateReader<wire::Waypoint>();
  auto writer = pw.CreateWriter<wire::Waypoint>();
  ASSERT_TRUE(writer->WaitForMatched(1, kMatchTimeout)) << "writer never matched";
  ASSERT_TRUE(reader->WaitForMatched(1, kMatchTimeout)) << "reader never matched";
  wire::Waypoint bad_agent, bad_pos, good;
  bad_agent.agent_id = 7;  // no such agent
  bad_pos.agent_id = 1;
  bad_pos.x_m = std::numeric_limits<double>::quiet_NaN();
  good.agent_id = 2;
  good.step = 3;
  good.x_m = 1.5;
  good.y_m = 2.5;
  good.max_speed_m_s = 0.05;
  // Different instances (key agent_id): none replaces another in the reader's cache.
  ASSERT_TRUE(writer->Write(bad_agent));
  ASSERT_TRUE(writer->Write(bad_pos));
  ASSERT_TRUE(writer->Write(good));
  wire::Waypoint r;
  ASSERT_TRUE(reader->Take(&r, kSampleTimeout)) << "the admissible sample did not arrive";
  EXPECT_TRUE(r == good) << ToJson(r);
  ASSERT_TRUE(writer->WaitForAcks(kSampleTimeout));
  EXPECT_FALSE(reader->Take(&r, 200ms)) << "an inadmissible sample was delivered: " << ToJson(r);
  EXPECT_EQ(reader->refused(), 2);
}

// A Waypoint travels in its formation's partition (qos.hpp): formation 0's reader never matches
// formation 1's planner, a reader of every formation (coplan-topic's) gets both.
TEST_P(Interop, WaypointsStayInTheirFormationsPartition) {
  const Direction d = GetParam();
  const int domain = 40 + static_cast<int>(d.writer) * 2 + static_cast<int>(d.reader);
  Participant pw(Opt(d.writer, domain)), pr(Opt(d.reader, domain));
  auto r0 = pr.CreateReader<wire::Waypoint>(nullptr, {FormationPartition(0)});
  auto r1 = pr.CreateReader<wire::Waypoint>(nullptr, {FormationPartition(1)});
  auto all = pr.CreateReader<wire::Waypoint>(nullptr, AllFormationPartitions());
  auto w0 = pw.CreateWriter<wire::Waypoint>({FormationPartition(0)});
  auto w1 = pw.CreateWriter<wire::Waypoint>({FormationPartition(1)});
  ASSERT_TRUE(w0->WaitForMatched(2, kMatchTimeout)) << "formation 0's writer: " << w0->Matched() << " readers";
  ASSERT_TRUE(w1->WaitForMatched(2, kMatchTimeout)) << "formation 1's writer: " << w1->Matched() << " readers";
  ASSERT_TRUE(all->WaitForMatched(2, kMatchTimeout));
  // Discovery is complete on both writers: each has exactly its formation's reader and the all-reader.
  EXPECT_EQ(w0->Matched(), 2);
  EXPECT_EQ(w1->Matched(), 2);
  EXPECT_EQ(r0->Matched(), 1);
  EXPECT_EQ(r1->Matched(), 1);
  wire::Waypoint a, b;
  a.agent_id = 0;
  a.formation_id = 0;
  a.x_m = 1;
  b.agent_id = 1;
  b.formation_id = 1;
  b.x_m = 2;
  ASSERT_TRUE(w1->Write(b));
  ASSERT_TRUE(w0->Write(a));
  wire::Waypoint got;
  ASSERT_TRUE(r0->Take(&got, kSampleTimeout));
  EXPECT_TRUE(got == a) << ToJson(got);
  ASSERT_TRUE(r1->Take(&got, kSampleTimeout));
  EXPECT_TRUE(got == b) << ToJson(got);
  int seen = 0;
  while (seen < 2 && all->Take(&got, kSampleTimeout)) ++seen;
  EXPECT_EQ(seen, 2);
  ASSERT_TRUE(w1->WaitForAcks(kSampleTimeout));
  EXPECT_FALSE(r0->Take(&got, 200ms)) << "formation 0's reader got another formation's waypoint: " << ToJson(got);
}

// --naming ros2 (qos.hpp): the mission's topics and types as ROS 2 names them, keyless, seen by
// a ROS 2-named participant of the other vendor (in a namespace too), not by a coplan-named one.
TEST_P(Interop, Ros2NamingNamesTopicsAndTypesAsRos2Does) {
  const Direction d = GetParam();
  const int domain = 50 + static_cast<int>(d.writer) * 2 + static_cast<int>(d.reader);
  TransportOptions ow = Opt(d.writer, domain), orr = Opt(d.reader, domain), oc = Opt(d.reader, domain);
  ow.naming = orr.naming = Naming::kRos2;
  ow.ros2_namespace = orr.ros2_namespace = "lab/team_a";
  Participant pw(ow), pr(orr), pc(oc);
  auto reader = pr.CreateReader<wire::Measurement>();
  auto coplan_named = pc.CreateReader<wire::Measurement>();
  pw.SetSender(3);
  auto writer = pw.CreateWriter<wire::Measurement>();  // in coplan.agent.3 and the default partition
  ASSERT_TRUE(writer->WaitForMatched(1, kMatchTimeout));
  ASSERT_TRUE(reader->WaitForMatched(1, kMatchTimeout));
  const wire::Measurement m = MakeSample<wire::Measurement>(7);
  ASSERT_TRUE(writer->Write(m));
  wire::Measurement got;
  ASSERT_TRUE(reader->Take(&got, kSampleTimeout));
  EXPECT_TRUE(got == m) << ToJson(got);
  const DiscoveredTopic want{"rt/lab/team_a/coplan/measurement", "coplan_msgs::msg::dds_::Measurement_"};
  const auto topics = pr.Topics();
  EXPECT_NE(std::find(topics.begin(), topics.end(), want), topics.end())
      << "the reader's participant did not discover " << want.topic << " of type " << want.type;
  ASSERT_TRUE(writer->WaitForAcks(kSampleTimeout));
  EXPECT_EQ(writer->Matched(), 1) << "a coplan-named reader matched a ROS 2-named writer";
  EXPECT_FALSE(coplan_named->Take(&got, 200ms));
}

// The ROS 2 standard messages (ros2_std.hpp) on ROS 2 topics, every field across the vendors. The
// readers are best effort (ROS 2's sensor-data subscribers): a sample is written until one arrives.
template <class T>
void StdRoundTrip(Participant& pw, Participant& pr, const std::string& topic, const T& sent) {
  auto reader = pr.CreateStdReader<T>(topic);
  auto writer = pw.CreateStdWriter<T>(topic);
  ASSERT_TRUE(writer->WaitForMatched(1, kMatchTimeout)) << topic;
  ASSERT_TRUE(reader->WaitForMatched(1, kMatchTimeout)) << topic;
  T got;
  const auto deadline = std::chrono::steady_clock::now() + kSampleTimeout;
  bool arrived = false;
  while (!arrived && std::chrono::steady_clock::now() < deadline) {
    ASSERT_TRUE(writer->Write(sent));
    arrived = reader->Take(&got, 200ms);
  }
  ASSERT_TRUE(arrived) << topic << ": nothing arrived";
  EXPECT_TRUE(got == sent) << topic << " arrived changed";
}

TEST_P(Interop, Ros2StandardMessages) {
  const Direction d = GetParam();
  const int domain = 60 + static_cast<int>(d.writer) * 2 + static_cast<int>(d.reader);
  Participant pw(Opt(d.writer, domain)), pr(Opt(d.reader, domain));
  wire::Odometry o;
  o.stamp = wire::ToRos2Time(1798171136969321714LL);
  o.frame_id = "robot_3/odom";
  o.child_frame_id = "robot_3/base_link";
  o.pose = {1.25, -0.5, 0.0, 0.0, 0.0, 0.3826834323650898, 0.9238795325112867};
  for (int i = 0; i < 36; ++i) o.pose_covariance[static_cast<size_t>(i)] = i * 1e-4;
  o.vx = 0.05;
  o.wz = -0.25;
  o.twist_covariance[35] = 0.01;
  StdRoundTrip(pw, pr, wire::Ros2Topic("robot_3", "odom"), o);
  StdRoundTrip(pw, pr, wire::Ros2Topic("robot_3", "cmd_vel"), wire::Twist{0.04, 0, 0, 0, 0, 0.7});
  wire::GasSensor g;
  g.stamp = {17, 500};
  g.frame_id = "robot_3/k30";
  g.raw = 412.5;
  g.raw_units = wire::kGasUnitsPpm;
  g.calib_b = -1;
  StdRoundTrip(pw, pr, wire::Ros2Topic("robot_3", "gas_sensor"), g);
  wire::OccupancyGrid m;
  m.frame_id = "map";
  m.resolution = 0.05f;
  m.width = 3;
  m.height = 2;
  m.origin.x = -1;
  m.data = {-1, 0, 1, 50, 99, 100};
  StdRoundTrip(pw, pr, wire::Ros2Topic("", "coplan/map"), m);
  wire::GridMap gm;
  gm.frame_id = "map";
  gm.resolution = 0.05;
  gm.length_x = 0.15;
  gm.length_y = 0.1;
  gm.pose.x = 1.75;
  gm.layers = {"mean", "std"};
  gm.data = {wire::Float32MultiArray{{{"column_index", 2, 6}, {"row_index", 3, 3}}, 0, {1, 2, 3, 4, 5, 6}},
             wire::Float32MultiArray{{{"column_index", 2, 6}, {"row_index", 3, 3}}, 0, {0.5f, 0, 0, 0, 0, 0.25f}}};
  gm.inner_start_index = 1;
  StdRoundTrip(pw, pr, wire::Ros2Topic("", "coplan/grid_map"), gm);
  EXPECT_EQ(wire::FromRos2Time(o.stamp), 1798171136969321714LL);
}

TEST(TransportOptions, Ros2NamesAndNamespaces) {
  EXPECT_EQ(Ros2TopicName(wire::TopicKind::kMeasurement, ""), "rt/coplan/measurement");
  EXPECT_EQ(Ros2TopicName(wire::TopicKind::kFieldMap, "lab"), "rt/lab/coplan/field_map");
  EXPECT_EQ(Ros2TopicName(wire::TopicKind::kCenterEstimate, "a/b_1"), "rt/a/b_1/coplan/center_estimate");
  EXPECT_EQ(Ros2TypeName(wire::TopicKind::kWaypoint), "coplan_msgs::msg::dds_::Waypoint_");
  for (const char* bad : {"/lab", "lab/", "a//b", "1lab", "la-b", "a__b", "la b"})
    EXPECT_NE(Ros2NamespaceProblem(bad), "") << bad;
  for (const char* good : {"", "lab", "_lab/team_a", "r2d2"}) EXPECT_EQ(Ros2NamespaceProblem(good), "") << good;
  TransportOptions o;
  o.ros2_namespace = "lab";
  std::string why;
  EXPECT_FALSE(o.IsValid(&why)) << "a namespace with coplan naming";
  o.naming = Naming::kRos2;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.ros2_namespace = "1lab";
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("1lab"), std::string::npos) << why;
  // A keyless topic keeps for all what a keyed one keeps per instance.
  const TopicQos m = QosFor(wire::TopicKind::kMeasurement), w = KeylessQos(m, true), r = KeylessQos(m, false);
  EXPECT_EQ(w.depth, m.depth * m.writer_instances);
  EXPECT_EQ(r.depth, m.depth * m.max_instances);
  EXPECT_EQ(r.max_instances, 1);
  EXPECT_EQ(WithDefaultPartition({"coplan.agent.1"}, Naming::kRos2), (std::vector<std::string>{"coplan.agent.1", ""}));
  EXPECT_TRUE(WithDefaultPartition({}, Naming::kRos2).empty());
  EXPECT_EQ(WithDefaultPartition({"x"}, Naming::kCoplan), std::vector<std::string>{"x"});
}

TEST(TransportOptions, RefusesBadDomainAndAddresses) {
  TransportOptions o;
  o.domain_id = 233;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("233"), std::string::npos);
  o.domain_id = 0;
  o.interfaces = {"eth0"};
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(Participant{o}, TransportError);
}

}  // namespace
}  // namespace coplan
