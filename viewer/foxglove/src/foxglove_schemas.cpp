// The JSON schemas of the derived channels (foxglove_view.hpp), written for coplan from the
// Foxglove message reference (docs.foxglove.dev, "Message schemas"): Foxglove's panels know the
// foxglove.* types by name; the schemas say the fields' types to its JSON reader.
#include "foxglove_schemas.hpp"

#include <nlohmann/json.hpp>

namespace coplan {
namespace {

using nlohmann::json;

json Num() { return {{"type", "number"}}; }
json Int() { return {{"type", "integer"}}; }
json Str() { return {{"type", "string"}}; }
json Obj(json props) { return {{"type", "object"}, {"properties", std::move(props)}}; }
json Arr(json items) { return {{"type", "array"}, {"items", std::move(items)}}; }
json Time() { return Obj({{"sec", Int()}, {"nsec", Int()}}); }
json Vec3() { return Obj({{"x", Num()}, {"y", Num()}, {"z", Num()}}); }
json Quat() { return Obj({{"x", Num()}, {"y", Num()}, {"z", Num()}, {"w", Num()}}); }
json Pose() { return Obj({{"position", Vec3()}, {"orientation", Quat()}}); }
json Color() { return Obj({{"r", Num()}, {"g", Num()}, {"b", Num()}, {"a", Num()}}); }

std::string Schema(const std::string& title, json props) {
  json s = Obj(std::move(props));
  s["title"] = title;
  s["$schema"] = "https://json-schema.org/draft/2020-12/schema";
  return s.dump();
}

json Primitive(json extra) {
  json p = {{"pose", Pose()}, {"color", Color()}};
  for (auto& [k, v] : extra.items()) p[k] = v;
  return Obj(p);
}

}  // namespace

std::string GridSchema() {
  return Schema("foxglove.Grid", {{"timestamp", Time()},
                                  {"frame_id", Str()},
                                  {"pose", Pose()},
                                  {"column_count", Int()},
                                  {"cell_size", Obj({{"x", Num()}, {"y", Num()}})},
                                  {"row_stride", Int()},
                                  {"cell_stride", Int()},
                                  {"fields", Arr(Obj({{"name", Str()}, {"offset", Int()}, {"type", Int()}}))},
                                  {"data", {{"type", "string"}, {"contentEncoding", "base64"}}}});
}

std::string SceneUpdateSchema() {
  const json entity = Obj({{"timestamp", Time()},
                           {"frame_id", Str()},
                           {"id", Str()},
                           {"lifetime", Obj({{"sec", Int()}, {"nsec", Int()}})},
                           {"frame_locked", {{"type", "boolean"}}},
                           {"metadata", Arr(Obj({{"key", Str()}, {"value", Str()}}))},
                           {"spheres", Arr(Primitive({{"size", Vec3()}}))},
                           {"cubes", Arr(Primitive({{"size", Vec3()}}))},
                           {"texts", Arr(Primitive({{"billboard", {{"type", "boolean"}}},
                                                    {"font_size", Num()},
                                                    {"scale_invariant", {{"type", "boolean"}}},
                                                    {"text", Str()}}))}});
  return Schema(
      "foxglove.SceneUpdate",
      {{"deletions", Arr(Obj({{"timestamp", Time()}, {"type", Int()}, {"id", Str()}}))}, {"entities", Arr(entity)}});
}

std::string ThetaSchema() {
  return Schema("coplan.Theta", {{"formation_id", Int()},
                                 {"step", Int()},
                                 {"terms", Arr(Str())},
                                 {"theta", {{"type", "object"}, {"additionalProperties", Num()}}},
                                 {"std", {{"type", "object"}, {"additionalProperties", Num()}}},
                                 {"updates", Int()},
                                 {"valid", {{"type", "boolean"}}}});
}

std::string HealthSchema() {
  return Schema("coplan.Health", {{"process", Str()},
                                  {"step", Int()},
                                  {"health", Str()},
                                  {"agent_id", Int()},
                                  {"formation_id", Int()},
                                  {"missed_steps", Int()},
                                  {"rejected_waypoints", Int()},
                                  {"rejected_readings", Int()},
                                  {"refused_readings", Int()},
                                  {"lost_agents", Arr(Int())}});
}

std::string MapStatsSchema() {
  return Schema("coplan.MapStats", {{"map_id", Int()},
                                    {"step", Int()},
                                    {"mean", Num()},
                                    {"max", Num()},
                                    {"mean_std", Num()},
                                    {"max_std", Num()},
                                    {"units", Str()}});
}

}  // namespace coplan
