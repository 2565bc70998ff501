#include "coplan/foxglove_view.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <sstream>

#include <nlohmann/json.hpp>

#include "coplan/cdr_codec.hpp"

#include "foxglove_schemas.hpp"

namespace coplan {
namespace {

using nlohmann::json;

enum Derived { kMap, kScene, kTheta, kHealth, kMapStats, kDerived };
constexpr int kFloat32 = 7;  // foxglove.NumericType FLOAT32

// Text from the wire (units, term names) may be any bytes: invalid UTF-8 is replaced, not thrown.
std::string Dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

json Time(int64_t ns) { return {{"sec", ns / 1000000000}, {"nsec", ns % 1000000000}}; }
json Pose(double x, double y) {
  return {{"position", {{"x", x}, {"y", y}, {"z", 0.0}}}, {"orientation", {{"x", 0}, {"y", 0}, {"z", 0}, {"w", 1}}}};
}
json Color(double r, double g, double b, double a = 1.0) { return {{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }
json Size(double s, double z) { return {{"x", s}, {"y", s}, {"z", z}}; }

const char* HealthName(int h) {
  switch (h) {
    case wire::kHealthOk:
      return "ok";
    case wire::kHealthDegraded:
      return "degraded";
    case wire::kHealthFailed:
      return "failed";
    case wire::kHealthRejoining:
      return "rejoining";
    default:
      return "unknown";
  }
}

std::vector<std::string> SplitTerms(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string t; std::getline(in, t, ',');) out.push_back(t);
  return out;
}

// An entity of the scene: one kind of marker (spheres or cubes) with a label each.
json Entity(const std::string& id, int64_t t) {
  return {{"timestamp", Time(t)},     {"frame_id", "domain"},   {"id", id},
          {"lifetime", Time(0)},      {"frame_locked", false},  {"metadata", json::array()},
          {"spheres", json::array()}, {"cubes", json::array()}, {"texts", json::array()}};
}
void Mark(json* e, const char* shape, double x, double y, double size, json color, const std::string& label) {
  (*e)[shape].push_back({{"pose", Pose(x, y)}, {"size", Size(size, size)}, {"color", std::move(color)}});
  if (!label.empty())
    (*e)["texts"].push_back({{"pose", Pose(x, y + size)},
                             {"billboard", true},
                             {"font_size", 12.0},
                             {"scale_invariant", true},
                             {"color", Color(1, 1, 1)},
                             {"text", label}});
}

}  // namespace

std::string Base64(const uint8_t* d, size_t n) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (size_t i = 0; i < n; i += 3) {
    const uint32_t v = (uint32_t{d[i]} << 16) | (i + 1 < n ? uint32_t{d[i + 1]} << 8 : 0) | (i + 2 < n ? d[i + 2] : 0);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < n ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < n ? kAlphabet[v & 63] : '=';
  }
  return out;
}

const std::vector<ChannelSpec>& MissionView::Channels() {
  static const std::vector<ChannelSpec> channels = [] {
    std::vector<ChannelSpec> c(kDerived);
    c[kMap] = {"/map", "json", "foxglove.Grid", "jsonschema", GridSchema()};
    c[kScene] = {"/scene", "json", "foxglove.SceneUpdate", "jsonschema", SceneUpdateSchema()};
    c[kTheta] = {"/theta", "json", "coplan.Theta", "jsonschema", ThetaSchema()};
    c[kHealth] = {"/health", "json", "coplan.Health", "jsonschema", HealthSchema()};
    c[kMapStats] = {"/map_stats", "json", "coplan.MapStats", "jsonschema", MapStatsSchema()};
    for (int k = 0; k < wire::kTopicKinds; ++k) {
      const auto kind = static_cast<wire::TopicKind>(k);
      c.push_back({std::string("/") + wire::TopicName(kind), "cdr", wire::TypeName(kind), "omgidl", CoplanIdl()});
    }
    return c;
  }();
  return channels;
}

int MissionView::ChannelOf(const std::string& topic) {
  const auto& c = Channels();
  for (size_t i = 0; i < c.size(); ++i)
    if (c[i].topic == topic) return static_cast<int>(i);
  return -1;
}

int MissionView::PassThroughChannel(wire::TopicKind k) { return kDerived + static_cast<int>(k); }

std::vector<wire::TopicKind> MissionView::OffPathKinds() {
  return {wire::TopicKind::kFieldMap, wire::TopicKind::kAgentStatus, wire::TopicKind::kMapProbe,
          wire::TopicKind::kParameters};
}

std::vector<ViewMessage> MissionView::On(wire::TopicKind k, const void* p, int64_t t) {
  std::vector<ViewMessage> out;
  const std::vector<uint8_t> cdr = ToCdr(k, p);
  out.push_back({PassThroughChannel(k), t, std::string(cdr.begin(), cdr.end())});
  switch (k) {
    case wire::TopicKind::kFieldMap:
      OnMap(*static_cast<const wire::FieldMap*>(p), t, &out);
      break;
    case wire::TopicKind::kAgentStatus: {
      const auto& s = *static_cast<const wire::AgentStatus*>(p);
      if (s.step > scene_step_) {  // a later step begins: the scene of the steps before, whole
        if (scene_step_ >= 0) out.push_back({kScene, t, Scene(t)});
        scene_step_ = s.step;
      }
      Agent& a = agents_[s.agent_id];
      a.x = s.x_m, a.y = s.y_m, a.formation = s.formation_id, a.health = s.health;
      json h = {{"process", "agent " + std::to_string(s.agent_id)},
                {"agent_id", s.agent_id},
                {"formation_id", s.formation_id},
                {"step", s.step},
                {"health", HealthName(s.health)},
                {"missed_steps", s.missed_steps},
                {"rejected_waypoints", s.rejected_waypoints}};
      out.push_back({kHealth, t, Dump(h)});
      break;
    }
    case wire::TopicKind::kCenterEstimate: {
      const auto& e = *static_cast<const wire::CenterEstimate*>(p);
      Formation& f = formations_[e.formation_id];
      f.cx = e.center_x_m, f.cy = e.center_y_m, f.has_estimate = true;
      // The formation's filter (coplan-fusion, or the consensus shares): its estimate's state.
      json h = {{"process", "fusion " + std::to_string(e.formation_id)},
                {"formation_id", e.formation_id},
                {"step", e.step},
                {"health", e.valid ? "ok" : "invalid"},
                {"rejected_readings", e.rejected_readings},
                {"refused_readings", e.refused_readings},
                {"lost_agents", e.lost_agents}};
      out.push_back({kHealth, t, Dump(h)});
      break;
    }
    case wire::TopicKind::kWaypoint: {
      const auto& w = *static_cast<const wire::Waypoint*>(p);
      Agent& a = agents_[w.agent_id];
      a.has_waypoint = true, a.wx = w.x_m, a.wy = w.y_m;
      Formation& f = formations_[w.formation_id];
      if (w.step > f.planned_step) {  // the formation's planner, once per step
        f.planned_step = w.step;
        json h = {{"process", "planner " + std::to_string(w.formation_id)},
                  {"formation_id", w.formation_id},
                  {"step", w.step},
                  {"health", "ok"}};
        out.push_back({kHealth, t, Dump(h)});
      }
      break;
    }
    case wire::TopicKind::kMapProbe: {
      const auto& m = *static_cast<const wire::MapProbe*>(p);
      Formation& f = formations_[m.formation_id];
      f.has_target = m.has_target, f.tx = m.target_x_m, f.ty = m.target_y_m;
      if (m.step > probed_step_) {  // the mapper, once per step
        probed_step_ = m.step;
        json h = {{"process", "mapper"}, {"step", m.step}, {"health", "ok"}};
        out.push_back({kHealth, t, Dump(h)});
      }
      break;
    }
    case wire::TopicKind::kParameters: {
      const auto& s = *static_cast<const wire::Parameters*>(p);
      const std::vector<std::string> terms = SplitTerms(s.terms);
      json th = json::object(), sd = json::object();
      const size_t m = terms.size();
      const bool cov_ok = s.cov.size() == m * m;
      for (size_t i = 0; i < m && i < s.theta.size(); ++i) {
        th[terms[i]] = s.theta[i];
        if (cov_ok) sd[terms[i]] = std::sqrt(std::max(0.0, s.cov[i * m + i]));
      }
      json j = {{"formation_id", s.formation_id}, {"step", s.step},  {"terms", terms}, {"theta", th}, {"std", sd},
                {"updates", s.updates},           {"valid", s.valid}};
      out.push_back({kTheta, t, Dump(j)});
      break;
    }
    default:
      break;
  }
  return out;
}

void MissionView::OnMap(const wire::FieldMap& m, int64_t t, std::vector<ViewMessage>* out) {
  const size_t n = static_cast<size_t>(m.nx) * m.ny;
  if (m.nx == 0 || m.ny == 0 || m.values.size() != n || (!m.std_values.empty() && m.std_values.size() != n)) return;
  if (map_id_ < 0 || m.map_id < map_id_) map_id_ = m.map_id;
  if (m.map_id != map_id_) return;
  std::vector<uint8_t> data(n * 8);
  double sum = 0, mx = -INFINITY, sum_std = 0, max_std = 0;
  for (size_t i = 0; i < n; ++i) {
    const float sd = m.std_values.empty() ? 0.f : m.std_values[i];
    std::memcpy(&data[8 * i], &m.values[i], 4);
    std::memcpy(&data[8 * i + 4], &sd, 4);
    sum += m.values[i], mx = std::max(mx, double(m.values[i]));
    sum_std += sd, max_std = std::max(max_std, double(sd));
  }
  // Cells centred on the map's nodes: the grid's corner is half a cell before node (0, 0).
  json g = {
      {"timestamp", Time(t)},
      {"frame_id", "domain"},
      {"pose", Pose(m.x0_m - m.dx_m / 2, m.y0_m - m.dy_m / 2)},
      {"column_count", m.nx},
      {"cell_size", {{"x", m.dx_m}, {"y", m.dy_m}}},
      {"row_stride", m.nx * 8},
      {"cell_stride", 8},
      {"fields",
       {{{"name", "mean"}, {"offset", 0}, {"type", kFloat32}}, {{"name", "std"}, {"offset", 4}, {"type", kFloat32}}}},
      {"data", Base64(data.data(), data.size())}};
  out->push_back({kMap, t, Dump(g)});
  json s = {{"map_id", m.map_id},      {"step", m.step},     {"mean", sum / n}, {"max", mx},
            {"mean_std", sum_std / n}, {"max_std", max_std}, {"units", m.units}};
  out->push_back({kMapStats, t, Dump(s)});
}

std::string MissionView::Scene(int64_t t) const {
  json agents = Entity("agents", t), centres = Entity("centres", t), waypoints = Entity("waypoints", t),
       targets = Entity("targets", t);
  std::map<int, std::array<double, 3>> sums;  // per formation: x, y, agents (centres without an estimate)
  for (const auto& [id, a] : agents_) {
    std::array<double, 3>& s = sums[a.formation];
    s[0] += a.x, s[1] += a.y, s[2] += 1;
    const bool ok = a.health == wire::kHealthOk;
    Mark(&agents, "spheres", a.x, a.y, 0.08, ok ? Color(0.9, 0.1, 0.1) : Color(0.6, 0.6, 0.6),
         "agent " + std::to_string(id));
    if (a.has_waypoint) Mark(&waypoints, "spheres", a.wx, a.wy, 0.04, Color(1, 0.6, 0), "");
  }
  std::map<int, Formation> shown = formations_;
  for (const auto& [id, s] : sums) {
    Formation& f = shown[id];
    if (!f.has_estimate) f.cx = s[0] / s[2], f.cy = s[1] / s[2];
  }
  for (const auto& [id, f] : shown) {
    Mark(&centres, "cubes", f.cx, f.cy, 0.06, Color(1, 1, 1, 0.8), "formation " + std::to_string(id));
    if (f.has_target) Mark(&targets, "cubes", f.tx, f.ty, 0.05, Color(0.2, 0.8, 1), "target " + std::to_string(id));
  }
  json u = {{"deletions", json::array()}, {"entities", {agents, centres, waypoints, targets}}};
  return Dump(u);
}

}  // namespace coplan
