#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <google/protobuf/descriptor.h>

#include "coplan/scenario.hpp"

namespace coplan {
namespace pb = google::protobuf;

namespace {

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream is(s);
  while (std::getline(is, cur, sep)) out.push_back(cur);
  return out;
}

double ParseDouble(const std::string& key, const std::string& v) {
  try {
    size_t pos = 0;
    const double d = std::stod(v, &pos);
    if (pos != v.size()) throw std::invalid_argument(v);
    return d;
  } catch (const std::exception&) {
    FailKey(key, "'" + QuoteValue(v) + "' is not a number");
  }
}

long long ParseInt(const std::string& key, const std::string& v) {
  try {
    size_t pos = 0;
    const long long d = std::stoll(v, &pos);
    if (pos != v.size()) throw std::invalid_argument(v);
    return d;
  } catch (const std::exception&) {
    FailKey(key, "'" + QuoteValue(v) + "' is not an integer");
  }
}

void SetScalar(pb::Message* m, const pb::FieldDescriptor* f, const std::string& key, const std::string& v) {
  const pb::Reflection* r = m->GetReflection();
  const bool rep = f->is_repeated();
  auto each = [&](auto fn) {
    if (!rep) return fn(v, -1);
    r->ClearField(m, f);
    for (const std::string& item : Split(v, ',')) fn(item, 0);
  };
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_DOUBLE:
      each([&](const std::string& s, int a) {
        a < 0 ? r->SetDouble(m, f, ParseDouble(key, s)) : r->AddDouble(m, f, ParseDouble(key, s));
      });
      break;
    case pb::FieldDescriptor::CPPTYPE_FLOAT:
      each([&](const std::string& s, int a) {
        a < 0 ? r->SetFloat(m, f, static_cast<float>(ParseDouble(key, s)))
              : r->AddFloat(m, f, static_cast<float>(ParseDouble(key, s)));
      });
      break;
    case pb::FieldDescriptor::CPPTYPE_INT32: {
      each([&](const std::string& s, int a) {
        const long long x = ParseInt(key, s);
        if (x < std::numeric_limits<int32_t>::min() || x > std::numeric_limits<int32_t>::max())
          FailKey(key, "out of range for int32");
        a < 0 ? r->SetInt32(m, f, static_cast<int32_t>(x)) : r->AddInt32(m, f, static_cast<int32_t>(x));
      });
      break;
    }
    case pb::FieldDescriptor::CPPTYPE_UINT64:
      each([&](const std::string& s, int a) {
        const long long x = ParseInt(key, s);
        if (x < 0) FailKey(key, "must be >= 0");
        a < 0 ? r->SetUInt64(m, f, static_cast<uint64_t>(x)) : r->AddUInt64(m, f, static_cast<uint64_t>(x));
      });
      break;
    case pb::FieldDescriptor::CPPTYPE_BOOL:
      each([&](const std::string& s, int a) {
        if (s != "true" && s != "false") FailKey(key, "'" + QuoteValue(s) + "' is not true or false");
        a < 0 ? r->SetBool(m, f, s == "true") : r->AddBool(m, f, s == "true");
      });
      break;
    case pb::FieldDescriptor::CPPTYPE_STRING:
      each([&](const std::string& s, int a) { a < 0 ? r->SetString(m, f, s) : r->AddString(m, f, s); });
      break;
    default:
      FailKey(key, "cannot be set with --set (type not supported)");
  }
}

}  // namespace

void ApplyOverride(config::Scenario* s, const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) FailKey("--set " + assignment, "expected dotted.key=value");
  const std::string key = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  pb::Message* m = s;
  const std::vector<std::string> parts = Split(key, '.');
  for (size_t i = 0; i < parts.size(); ++i) {
    const pb::Descriptor* d = m->GetDescriptor();
    const pb::FieldDescriptor* f = d->FindFieldByName(parts[i]);
    if (!f) FailKey(key, "unknown key '" + parts[i] + "' in " + d->name());
    const pb::Reflection* r = m->GetReflection();
    const bool last = i + 1 == parts.size();
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (last) FailKey(key, "is a section, not a value");
      if (f->is_repeated()) {
        if (i + 1 >= parts.size()) FailKey(key, "needs an index");
        const long long idx = ParseInt(key, parts[i + 1]);
        const int size = r->FieldSize(*m, f);
        if (idx < 0 || idx > size)
          FailKey(key, "index " + parts[i + 1] + " out of range (have " + std::to_string(size) + ")");
        m = idx == size ? r->AddMessage(m, f) : r->MutableRepeatedMessage(m, f, static_cast<int>(idx));
        ++i;
        if (i + 1 == parts.size()) FailKey(key, "is a section, not a value");
      } else {
        m = r->MutableMessage(m, f);
      }
      continue;
    }
    if (!last) FailKey(key, "'" + parts[i] + "' is a value, not a section");
    SetScalar(m, f, key, value);
  }
}

}  // namespace coplan
