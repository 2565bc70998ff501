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

// One spelling per key and one JSON type per field, as --set requires: the protobuf parser also
// takes a key's camelCase alias ("lxM" for lx_m: a second spelling the duplicate-key check does
// not see), null for any value, quoted numbers ("0x10"), a scalar for a list, and the strings
// "yes", "no", "1", "t" for a boolean. Each is refused naming the key and where it stands.
std::string Shown(const nlohmann::json& v) { return QuoteValue(v.dump()); }

// "FILE:LINE:COL" of the first occurrence of "key" in the text (the key's place, for a message).
std::string Where(const std::string& json, const std::string& origin, const std::string& key) {
  const size_t at = json.find("\"" + key + "\"");
  if (at == std::string::npos) return origin;
  const size_t line = 1 + static_cast<size_t>(std::count(json.begin(), json.begin() + static_cast<long>(at), '\n'));
  const size_t nl = at == 0 ? std::string::npos : json.rfind('\n', at - 1);
  const size_t col = nl == std::string::npos ? at + 1 : at - nl;
  return origin + ":" + std::to_string(line) + ":" + std::to_string(col);
}

// The JSON type a scalar field takes: "true or false", "a number" or "a string".
bool ScalarMatches(const pb::FieldDescriptor* f, const nlohmann::json& x, const char** expected) {
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_BOOL:
      *expected = "true or false";
      return x.is_boolean();
    case pb::FieldDescriptor::CPPTYPE_STRING:
    case pb::FieldDescriptor::CPPTYPE_ENUM:
      *expected = "a string";
      return x.is_string();
    case pb::FieldDescriptor::CPPTYPE_MESSAGE:
      *expected = "an object";
      return x.is_object();
    default:
      *expected = "a number";
      return x.is_number();
  }
}

void RequireStrictTypes(const nlohmann::json& v, const pb::Descriptor* d, const std::string& prefix,
                        const std::string& json, const std::string& origin) {
  if (!v.is_object()) return;  // the protobuf parser names any other mismatch
  for (const auto& [key, value] : v.items()) {
    const pb::FieldDescriptor* f = d->FindFieldByName(key);
    const auto bad = [&](const std::string& why) {
      throw ConfigError(Where(json, origin, key) + ": " + prefix + key + ": " + why);
    };
    if (f == nullptr) {
      if (const pb::FieldDescriptor* alias = d->FindFieldByCamelcaseName(key))
        bad("spell it " + alias->name() + " (one spelling per key: the schema's names, snake_case)");
      continue;  // unknown: refused by the protobuf parser, with its name
    }
    if (value.is_null()) bad("null is not a value (leave the key out for its default)");
    const char* expected = "";
    if (f->is_repeated()) {
      if (!value.is_array()) bad("expected a list [...], got " + Shown(value));
      for (size_t i = 0; i < value.size(); ++i) {
        if (!ScalarMatches(f, value[i], &expected))
          bad("item " + std::to_string(i) + ": expected " + expected + ", got " + Shown(value[i]));
        if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE)
          RequireStrictTypes(value[i], f->message_type(), prefix + key + "[" + std::to_string(i) + "].", json, origin);
      }
      continue;
    }
    if (!ScalarMatches(f, value, &expected)) bad(std::string("expected ") + expected + ", got " + Shown(value));
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE)
      RequireStrictTypes(value, f->message_type(), prefix + key + ".", json, origin);
  }
}
}  // namespace

config::Scenario ParseScenarioJson(const std::string& json, const std::string& origin) {
  RequireStrictTypes(RequireStrictJson(json, origin), config::Scenario::descriptor(), "", json, origin);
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
  RequireReadableFile(path, kMaxScenarioBytes, "a scenario");
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseScenarioJson(ss.str(), path);
}

}  // namespace coplan
