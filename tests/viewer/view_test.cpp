// The Foxglove view of a mission (viewer/foxglove) and the protocol's parser (viewer/node), as
// units: what each channel carries for known samples, and how client messages are taken.
#include <algorithm>
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "coplan/cdr_codec.hpp"
#include "coplan/foxglove_view.hpp"

#include "ws_protocol.hpp"

namespace coplan {
namespace {

using nlohmann::json;

std::vector<uint8_t> FromBase64(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  };
  std::vector<uint8_t> out;
  int bits = 0, acc = 0;
  for (char c : s) {
    const int v = val(c);
    if (v < 0) break;  // '=' padding
    acc = (acc << 6) | v, bits += 6;
    if (bits >= 8) out.push_back(static_cast<uint8_t>((acc >> (bits -= 8)) & 0xff));
  }
  return out;
}

const ViewMessage* On(const std::vector<ViewMessage>& ms, const std::string& topic) {
  const int c = MissionView::ChannelOf(topic);
  for (const auto& m : ms)
    if (m.channel == c) return &m;
  return nullptr;
}

wire::FieldMap Map(int map_id, int step) {
  wire::FieldMap m;
  m.map_id = map_id, m.step = step, m.nx = 3, m.ny = 2, m.x0_m = 0, m.y0_m = 0, m.dx_m = 0.5, m.dy_m = 0.25;
  m.units = "ppm";
  m.values = {1, 2, 3, 4, 5, 6};
  m.std_values = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f};
  return m;
}

TEST(FoxgloveView, TheGridCarriesTheMapAndItsStdCentredOnTheNodes) {
  MissionView v;
  const wire::FieldMap m = Map(0, 25);
  const auto out = v.On(wire::TopicKind::kFieldMap, &m, 7);
  const ViewMessage* g = On(out, "/map");
  ASSERT_NE(g, nullptr);
  const json j = json::parse(g->payload);
  EXPECT_EQ(j["column_count"], 3);
  EXPECT_EQ(j["row_stride"], 24);
  EXPECT_DOUBLE_EQ(j["pose"]["position"]["x"].get<double>(), -0.25);  // half a cell before node 0
  EXPECT_DOUBLE_EQ(j["pose"]["position"]["y"].get<double>(), -0.125);
  const std::vector<uint8_t> data = FromBase64(j["data"]);
  ASSERT_EQ(data.size(), 6u * 8);
  for (size_t i = 0; i < 6; ++i) {
    float mean, sd;
    std::memcpy(&mean, &data[8 * i], 4);
    std::memcpy(&sd, &data[8 * i + 4], 4);
    EXPECT_EQ(mean, m.values[i]);
    EXPECT_EQ(sd, m.std_values[i]);
  }
  // The pass-through is the sample's CDR.
  const ViewMessage* raw = On(out, "/coplan/FieldMap");
  ASSERT_NE(raw, nullptr);
  wire::FieldMap back;
  EXPECT_EQ(FromCdr(wire::TopicKind::kFieldMap, reinterpret_cast<const uint8_t*>(raw->payload.data()),
                    raw->payload.size(), &back),
            "");
  EXPECT_EQ(back, m);
  EXPECT_NE(On(out, "/map_stats"), nullptr);
}

TEST(FoxgloveView, TheMapShownIsTheLowestMapIdSeen) {
  MissionView v;
  const wire::FieldMap agent2 = Map(3, 25), mapper = Map(0, 25);
  EXPECT_NE(On(v.On(wire::TopicKind::kFieldMap, &agent2, 1), "/map"), nullptr);  // none lower seen yet
  EXPECT_NE(On(v.On(wire::TopicKind::kFieldMap, &mapper, 2), "/map"), nullptr);
  EXPECT_EQ(On(v.On(wire::TopicKind::kFieldMap, &agent2, 3), "/map"), nullptr);  // the mapper's from now on
  wire::FieldMap bad = Map(0, 30);
  bad.values.pop_back();  // values do not fill the grid: no Grid (the pass-through still goes)
  const auto out = v.On(wire::TopicKind::kFieldMap, &bad, 4);
  EXPECT_EQ(On(out, "/map"), nullptr);
  EXPECT_NE(On(out, "/coplan/FieldMap"), nullptr);
}

TEST(FoxgloveView, ThetaCarriesEachTermsEstimateAndStd) {
  MissionView v;
  wire::Parameters p;
  p.formation_id = 1, p.step = 9, p.terms = "lap,adv_x", p.theta = {0.004, 0.0015}, p.cov = {4e-8, 0, 0, 9e-8};
  p.valid = true;
  const json j = json::parse(On(v.On(wire::TopicKind::kParameters, &p, 1), "/theta")->payload);
  EXPECT_EQ(j["step"], 9);
  EXPECT_DOUBLE_EQ(j["theta"]["lap"].get<double>(), 0.004);
  EXPECT_DOUBLE_EQ(j["std"]["adv_x"].get<double>(), 3e-4);
}

TEST(FoxgloveView, TheSceneComesOncePerStepWithEveryAgent) {
  MissionView v;
  int scenes = 0;
  for (int k = 0; k < 3; ++k)
    for (int a = 0; a < 4; ++a) {
      wire::AgentStatus s;
      s.agent_id = a, s.step = k, s.x_m = a, s.y_m = k;
      const auto out = v.On(wire::TopicKind::kAgentStatus, &s, k);
      EXPECT_NE(On(out, "/health"), nullptr);
      if (const ViewMessage* m = On(out, "/scene")) {
        ++scenes;
        const json j = json::parse(m->payload);
        EXPECT_EQ(j["entities"][0]["id"], "agents");
        EXPECT_EQ(j["entities"][0]["spheres"].size(), 4u);
      }
    }
  EXPECT_EQ(scenes, 2);  // as steps 1 and 2 begin: the scenes of steps 0 and 1, every agent in each
}

// Off the path (coplan-foxglove --off-path): no CenterEstimate comes, so a formation's centre is
// its agents' mean position; once an estimate comes, its centre is the one drawn.
TEST(FoxgloveView, WithoutEstimatesACentreIsItsAgentsMean) {
  MissionView v;
  auto centre = [](const std::vector<ViewMessage>& out) {
    const ViewMessage* m = On(out, "/scene");
    EXPECT_NE(m, nullptr);
    const json j = json::parse(m->payload);
    EXPECT_EQ(j["entities"][1]["id"], "centres");
    EXPECT_EQ(j["entities"][1]["cubes"].size(), 2u);  // formations 0 and 1
    return j["entities"][1]["cubes"][0]["pose"]["position"];
  };
  for (int a = 0; a < 4; ++a) {  // formation 0: agents 0, 1 at x 1, 3; formation 1: agents 2, 3
    wire::AgentStatus s;
    s.agent_id = a, s.formation_id = a / 2, s.step = 0, s.x_m = 1 + 2 * (a % 2), s.y_m = 2 + a;
    v.On(wire::TopicKind::kAgentStatus, &s, 0);
  }
  wire::AgentStatus next;
  next.agent_id = 0, next.formation_id = 0, next.step = 1, next.x_m = 1, next.y_m = 2;
  const json p = centre(v.On(wire::TopicKind::kAgentStatus, &next, 1));
  EXPECT_DOUBLE_EQ(p["x"].get<double>(), 2.0);  // (1 + 3) / 2
  EXPECT_DOUBLE_EQ(p["y"].get<double>(), 2.5);  // (2 + 3) / 2
  wire::CenterEstimate e;
  e.formation_id = 0, e.step = 1, e.center_x_m = 7, e.center_y_m = 8;
  v.On(wire::TopicKind::kCenterEstimate, &e, 1);
  next.step = 2;
  const json q = centre(v.On(wire::TopicKind::kAgentStatus, &next, 2));
  EXPECT_DOUBLE_EQ(q["x"].get<double>(), 7.0);
  EXPECT_DOUBLE_EQ(q["y"].get<double>(), 8.0);
}

TEST(FoxgloveView, OffThePathIsNoReadingEstimateOrWaypoint) {
  const std::vector<wire::TopicKind> k = MissionView::OffPathKinds();
  for (wire::TopicKind on :
       {wire::TopicKind::kMeasurement, wire::TopicKind::kCenterEstimate, wire::TopicKind::kWaypoint})
    EXPECT_EQ(std::count(k.begin(), k.end(), on), 0);
  for (wire::TopicKind shown : {wire::TopicKind::kFieldMap, wire::TopicKind::kAgentStatus, wire::TopicKind::kParameters,
                                wire::TopicKind::kMapProbe})
    EXPECT_EQ(std::count(k.begin(), k.end(), shown), 1);  // the map, the agents, theta, the targets
}

TEST(FoxgloveView, TextThatIsNotUtf8IsReplacedNotThrown) {
  MissionView v;
  wire::FieldMap m = Map(0, 5);
  m.units = "\xff\xfe";
  std::vector<ViewMessage> out;
  ASSERT_NO_THROW(out = v.On(wire::TopicKind::kFieldMap, &m, 1));
  EXPECT_NO_THROW(json::parse(On(out, "/map_stats")->payload));
}

TEST(WsProtocol, SubscribeAndUnsubscribeAreTakenOthersRefusedWithAReason) {
  ClientRequest r = ParseClientText(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":2}]})", 18);
  ASSERT_EQ(r.kind, ClientRequest::kSubscribe);
  EXPECT_EQ(r.subscribe, (std::vector<std::pair<uint32_t, uint32_t>>{{7, 2}}));
  r = ParseClientText(R"({"op":"unsubscribe","subscriptionIds":[7]})", 18);
  ASSERT_EQ(r.kind, ClientRequest::kUnsubscribe);
  EXPECT_EQ(r.unsubscribe, std::vector<uint32_t>{7});
  EXPECT_NE(ParseClientText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":18}]})", 18)
                .error.find("no channel 18"),
            std::string::npos);
  EXPECT_NE(ParseClientText(R"({"op":"advertise","channels":[]})", 18).error.find("not supported"), std::string::npos);
  EXPECT_NE(ParseClientText("{", 18).error.find("not JSON"), std::string::npos);
  EXPECT_NE(ParseClientBinary(std::string("\x01\x00", 2)).error.find("binary op 1"), std::string::npos);
  // A status quoting cut UTF-8 is still JSON.
  EXPECT_NO_THROW(json::parse(Status(2, "\xc3")));
}

TEST(WsProtocol, MessageDataIsOpcodeSubscriptionTimeAndPayload) {
  const std::string m = MessageData(0x01020304u, 0x1122334455667788ull, "xy");
  ASSERT_EQ(m.size(), 15u);
  EXPECT_EQ(m[0], 1);
  EXPECT_EQ(static_cast<uint8_t>(m[1]), 0x04);  // little endian
  EXPECT_EQ(static_cast<uint8_t>(m[5]), 0x88);
  EXPECT_EQ(m.substr(13), "xy");
}

}  // namespace
}  // namespace coplan
