#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/json_util.h>
#include <nlohmann/json.hpp>

#include "coplan/scenario.hpp"

namespace coplan {
namespace pb = google::protobuf;

namespace {

// Strict JSON before the schema sees it: the protobuf parser accepts trailing commas and lets
// the last of duplicate keys win; a configuration with either is a mistake, named here. Returns the
// parsed document.
nlohmann::json RequireStrictJson(const std::string& json, const std::string& origin) {
  std::vector<std::set<std::string>> keys;  // keys seen, per open object
  std::vector<std::string> path;            // key path to the current value
  const auto cb = [&](int /*depth*/, nlohmann::json::parse_event_t e, nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (e == E::object_start) keys.emplace_back();
    if (e == E::object_end && !keys.empty()) keys.pop_back();
    if (e == E::key && !keys.empty()) {
      const std::string k = parsed.get<std::string>();
      if (!keys.back().insert(k).second) throw ConfigError(origin + ": key '" + k + "' appears twice in one object");
    }
    return true;
  };
  try {
    return nlohmann::json::parse(json, cb);
  } catch (const nlohmann::json::parse_error& e) {
    // Byte offset to line:column.
    const size_t at = std::min<size_t>(e.byte > 0 ? e.byte - 1 : 0, json.size());
    const size_t line = 1 + static_cast<size_t>(std::count(json.begin(), json.begin() + static_cast<long>(at), '\n'));
    const size_t nl = json.rfind('\n', at == 0 ? 0 : at - 1);
    const size_t col = nl == std::string::npos ? at + 1 : at - nl;
    std::string why = e.what();
    const size_t colon = why.rfind(": ");
    if (colon != std::string::npos) why = why.substr(colon + 2);
    throw ConfigError(origin + ":" + std::to_string(line) + ":" + std::to_string(col) + ": not strict JSON: " + why);
  } catch (const nlohmann::json::exception& e) {  // out_of_range: a number beyond a double (1e555)
    std::string why = e.what();
    const size_t bracket = why.find("] ");
    if (bracket != std::string::npos) why = why.substr(bracket + 2);
    throw ConfigError(origin + ": not strict JSON: " + why);
  }
}

// A boolean key must hold a JSON true or false, as --set requires: the protobuf parser also takes
// the strings "yes", "no", "1", "t"... and reads "yes" as true (a quoted value is a mistake here).
void RequireJsonBooleans(const nlohmann::json& v, const pb::Descriptor* d, const std::string& prefix,
                         const std::string& origin) {
  if (!v.is_object()) return;  // the protobuf parser names any other mismatch
  for (const auto& [key, value] : v.items()) {
    const pb::FieldDescriptor* f = d->FindFieldByName(key);
    if (f == nullptr) f = d->FindFieldByCamelcaseName(key);
    if (f == nullptr) continue;  // unknown: refused by the protobuf parser, with its name
    const std::string name = prefix + f->name();
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_BOOL) {
      const bool ok = f->is_repeated()
                          ? value.is_array() && std::all_of(value.begin(), value.end(),
                                                            [](const nlohmann::json& x) { return x.is_boolean(); })
                          : value.is_boolean();
      if (!ok) throw ConfigError(origin + ": " + name + ": expected true or false, got " + value.dump());
    } else if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (f->is_repeated() && value.is_array()) {
        for (size_t i = 0; i < value.size(); ++i)
          RequireJsonBooleans(value[i], f->message_type(), name + "[" + std::to_string(i) + "].", origin);
      } else {
        RequireJsonBooleans(value, f->message_type(), name + ".", origin);
      }
    }
  }
}
}  // namespace

config::Scenario ParseScenarioJson(const std::string& json, const std::string& origin) {
  RequireJsonBooleans(RequireStrictJson(json, origin), config::Scenario::descriptor(), "", origin);
  config::Scenario s;
  pb::util::JsonParseOptions opt;
  opt.ignore_unknown_fields = false;
  const auto st = pb::util::JsonStringToMessage(json, &s, opt);
  if (!st.ok()) {
    std::string msg(st.message());
    throw ConfigError(origin + ": " + msg);
  }
  return s;
}

config::Scenario LoadScenarioFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseScenarioJson(ss.str(), path);
}

}  // namespace coplan
