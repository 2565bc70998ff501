#include <cmath>
#include <functional>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <google/protobuf/descriptor.h>

#include "coplan/scenario.hpp"

namespace coplan {
namespace pb = google::protobuf;

void FailKey(const std::string& key, const std::string& why) { throw ConfigError(key + ": " + why); }

std::string QuoteValue(const std::string& v) {
  return v.size() > kQuotedValueChars ? v.substr(0, kQuotedValueChars) + "..." : v;
}

namespace {

using AtScalar = std::function<void(const pb::Message&, const pb::FieldDescriptor*, const std::string&, int)>;

// Visits every scalar field of m, set or defaulted, nested and repeated ones too, with its key
// ("formations[0].offsets[1].x_m") and its index (-1: not repeated).
void ForEachScalar(const pb::Message& m, const std::string& prefix, const AtScalar& at) {
  const pb::Descriptor* d = m.GetDescriptor();
  const pb::Reflection* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    const std::string key = prefix + f->name();
    const bool msg = f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE;
    if (!f->is_repeated()) {
      if (msg) ForEachScalar(r->GetMessage(m, f), key + ".", at);
      else at(m, f, key, -1);
      continue;
    }
    for (int k = 0; k < r->FieldSize(m, f); ++k) {
      const std::string item = key + "[" + std::to_string(k) + "]";
      if (msg) ForEachScalar(r->GetRepeatedMessage(m, f, k), item + ".", at);
      else at(m, f, item, k);
    }
  }
}

double NumberOf(const pb::Message& m, const pb::FieldDescriptor* f, int k) {
  const pb::Reflection* r = m.GetReflection();
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_DOUBLE:
      return k < 0 ? r->GetDouble(m, f) : r->GetRepeatedDouble(m, f, k);
    case pb::FieldDescriptor::CPPTYPE_FLOAT:
      return k < 0 ? r->GetFloat(m, f) : r->GetRepeatedFloat(m, f, k);
    case pb::FieldDescriptor::CPPTYPE_INT32:
      return k < 0 ? r->GetInt32(m, f) : r->GetRepeatedInt32(m, f, k);
    case pb::FieldDescriptor::CPPTYPE_INT64:
      return static_cast<double>(k < 0 ? r->GetInt64(m, f) : r->GetRepeatedInt64(m, f, k));
    case pb::FieldDescriptor::CPPTYPE_UINT32:
      return k < 0 ? r->GetUInt32(m, f) : r->GetRepeatedUInt32(m, f, k);
    case pb::FieldDescriptor::CPPTYPE_UINT64:
      return static_cast<double>(k < 0 ? r->GetUInt64(m, f) : r->GetRepeatedUInt64(m, f, k));
    default:
      throw std::logic_error("scenario.proto: " + f->full_name() + " is not a number");
  }
}

bool IsNumber(const pb::FieldDescriptor* f) {
  const auto t = f->cpp_type();
  return t != pb::FieldDescriptor::CPPTYPE_STRING && t != pb::FieldDescriptor::CPPTYPE_BOOL &&
         t != pb::FieldDescriptor::CPPTYPE_ENUM && t != pb::FieldDescriptor::CPPTYPE_MESSAGE;
}

bool IsFloatingPoint(const pb::FieldDescriptor* f) {
  return f->cpp_type() == pb::FieldDescriptor::CPPTYPE_DOUBLE || f->cpp_type() == pb::FieldDescriptor::CPPTYPE_FLOAT;
}

// A field's (range) option, parsed: "> 0", ">= 0", or "[lo, hi]" with either end open.
struct Range {
  double lo = -INFINITY, hi = INFINITY;
  bool lo_open = false, hi_open = false;
  bool Holds(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }
  static std::string Text(const std::string& spec) {
    return spec.front() == '>' ? "must be " + spec : "must be in " + spec;
  }
};

[[noreturn]] void BadSpec(const pb::FieldDescriptor* f, const std::string& option, const std::string& spec) {
  throw std::logic_error("scenario.proto: " + f->full_name() + ": (" + option + ") \"" + spec + "\" is malformed");
}

Range ParseRange(const pb::FieldDescriptor* f, const std::string& spec) {
  Range r;
  auto number = [&](const std::string& t) {
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || t.find_first_not_of(' ', used) != std::string::npos) BadSpec(f, "range", spec);
    return v;
  };
  if (spec.rfind(">=", 0) == 0) {
    r.lo = number(spec.substr(2));
  } else if (spec.rfind(">", 0) == 0) {
    r.lo = number(spec.substr(1));
    r.lo_open = true;
  } else {
    const size_t comma = spec.find(',');
    if (spec.size() < 5 || comma == std::string::npos || (spec.front() != '[' && spec.front() != '(') ||
        (spec.back() != ']' && spec.back() != ')'))
      BadSpec(f, "range", spec);
    r.lo_open = spec.front() == '(';
    r.hi_open = spec.back() == ')';
    r.lo = number(spec.substr(1, comma - 1));
    r.hi = number(spec.substr(comma + 1, spec.size() - comma - 2));
  }
  return r;
}

std::string Shown(double v) {
  std::ostringstream o;
  o << std::setprecision(12) << v;
  return o.str();
}

// A number: finite (a NaN or Inf in a configuration is never meant, and NaN passes every
// "v < lo" check after it), and in its (range) when it has one.
void CheckNumber(const pb::Message& m, const pb::FieldDescriptor* f, const std::string& key, int k) {
  const double v = NumberOf(m, f, k);
  if (IsFloatingPoint(f) && !std::isfinite(v)) FailKey(key, "must be a finite number");
  if (!f->options().HasExtension(config::range)) return;
  const std::string spec = f->options().GetExtension(config::range);
  if (!ParseRange(f, spec).Holds(v)) FailKey(key, Range::Text(spec) + ", got " + Shown(v));
}

// A string with (choices) "a|b|c" is one of them, when set or defaulted (a key with neither,
// such as score.mask, is resolved by the code that reads it).
void CheckChoice(const pb::Message& m, const pb::FieldDescriptor* f, const std::string& key, int k) {
  if (!f->options().HasExtension(config::choices)) return;
  const pb::Reflection* r = m.GetReflection();
  if (k < 0 && !r->HasField(m, f) && !f->has_default_value()) return;
  const std::string v = k < 0 ? r->GetString(m, f) : r->GetRepeatedString(m, f, k);
  const std::string spec = f->options().GetExtension(config::choices);
  std::string known;
  bool found = false;
  std::istringstream is(spec);
  for (std::string c; std::getline(is, c, '|');) {
    if (c.empty()) BadSpec(f, "choices", spec);
    found |= c == v;
    known += (known.empty() ? "" : ", ") + c;
  }
  if (!found) FailKey(key, "unknown value '" + QuoteValue(v) + "' (known: " + known + ")");
}

}  // namespace

void CheckSchema(const config::Scenario& s) {
  // Every number finite first (a NaN anywhere is named before any range).
  ForEachScalar(s, "", [](const pb::Message& m, const pb::FieldDescriptor* f, const std::string& key, int k) {
    if (IsFloatingPoint(f) && !std::isfinite(NumberOf(m, f, k))) FailKey(key, "must be a finite number");
  });
  ForEachScalar(s, "", [](const pb::Message& m, const pb::FieldDescriptor* f, const std::string& key, int k) {
    if (IsNumber(f)) CheckNumber(m, f, key, k);
    else if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_STRING) CheckChoice(m, f, key, k);
    else if (f->options().HasExtension(config::range) || f->options().HasExtension(config::choices))
      throw std::logic_error("scenario.proto: " + f->full_name() + ": (range) or (choices) on a field of another type");
  });
}

}  // namespace coplan
