#include "coplan/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/json_util.h>
#include <nlohmann/json.hpp>

#include "coplan/consensus_fusion.hpp"
#include "coplan/netcdf_field.hpp"
#include "coplan/sensor_grid_csv.hpp"

namespace coplan {
namespace pb = google::protobuf;

namespace {

[[noreturn]] void Fail(const std::string& key, const std::string& why) { throw ConfigError(key + ": " + why); }

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream is(s);
  while (std::getline(is, cur, sep)) out.push_back(cur);
  return out;
}

// Visits every floating-point value of m, set or defaulted, nested and repeated ones too, with
// its key ("formations[0].offsets[1].x_m").
void ForEachNumber(const pb::Message& m, const std::string& prefix,
                   const std::function<void(const pb::FieldDescriptor*, const std::string&, double)>& visit) {
  const pb::Descriptor* d = m.GetDescriptor();
  const pb::Reflection* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    const std::string key = prefix + f->name();
    const bool fp =
        f->cpp_type() == pb::FieldDescriptor::CPPTYPE_DOUBLE || f->cpp_type() == pb::FieldDescriptor::CPPTYPE_FLOAT;
    const bool msg = f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE;
    if (!fp && !msg) continue;
    auto value = [&](int k) {
      if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_FLOAT)
        return static_cast<double>(k < 0 ? r->GetFloat(m, f) : r->GetRepeatedFloat(m, f, k));
      return k < 0 ? r->GetDouble(m, f) : r->GetRepeatedDouble(m, f, k);
    };
    if (f->is_repeated()) {
      for (int k = 0; k < r->FieldSize(m, f); ++k) {
        const std::string at = key + "[" + std::to_string(k) + "]";
        if (msg) ForEachNumber(r->GetRepeatedMessage(m, f, k), at + ".", visit);
        else visit(f, at, value(k));
      }
    } else if (msg) {
      ForEachNumber(r->GetMessage(m, f), key + ".", visit);
    } else {
      visit(f, key, value(-1));
    }
  }
}

// Every floating-point key must be finite: a NaN or Inf in a configuration is never meant, and
// NaN passes every "v < lo" check after it.
void RequireFinite(const pb::Message& m) {
  ForEachNumber(m, "", [](const pb::FieldDescriptor*, const std::string& key, double v) {
    if (!std::isfinite(v)) Fail(key, "must be a finite number");
  });
}

// A field's (range) option, parsed: "> 0", ">= 0", or "[lo, hi]" with either end open.
struct Range {
  double lo = -INFINITY, hi = INFINITY;
  bool lo_open = false, hi_open = false;
  bool Holds(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }
  std::string Text(const std::string& spec) const {
    return spec.front() == '>' ? "must be " + spec : "must be in " + spec;
  }
};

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
    if (used == 0 || t.find_first_not_of(' ', used) != std::string::npos)
      throw std::logic_error("scenario.proto: " + f->full_name() + ": (range) \"" + spec + "\" is not a range");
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
      throw std::logic_error("scenario.proto: " + f->full_name() + ": (range) \"" + spec + "\" is not a range");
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

// Every number that has a (range) in the schema, set or default, is in it (after RequireFinite).
void RequireInRange(const pb::Message& m) {
  ForEachNumber(m, "", [](const pb::FieldDescriptor* f, const std::string& key, double v) {
    if (!f->options().HasExtension(config::range)) return;
    const std::string spec = f->options().GetExtension(config::range);
    if (f->cpp_type() != pb::FieldDescriptor::CPPTYPE_DOUBLE)
      throw std::logic_error("scenario.proto: " + f->full_name() + ": (range) on a field that is not a double");
    const Range rg = ParseRange(f, spec);
    if (!rg.Holds(v)) Fail(key, rg.Text(spec) + ", got " + Shown(v));
  });
}

double ParseDouble(const std::string& key, const std::string& v) {
  try {
    size_t pos = 0;
    const double d = std::stod(v, &pos);
    if (pos != v.size()) throw std::invalid_argument(v);
    return d;
  } catch (const std::exception&) {
    Fail(key, "'" + v + "' is not a number");
  }
}

long long ParseInt(const std::string& key, const std::string& v) {
  try {
    size_t pos = 0;
    const long long d = std::stoll(v, &pos);
    if (pos != v.size()) throw std::invalid_argument(v);
    return d;
  } catch (const std::exception&) {
    Fail(key, "'" + v + "' is not an integer");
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
          Fail(key, "out of range for int32");
        a < 0 ? r->SetInt32(m, f, static_cast<int32_t>(x)) : r->AddInt32(m, f, static_cast<int32_t>(x));
      });
      break;
    }
    case pb::FieldDescriptor::CPPTYPE_UINT64:
      each([&](const std::string& s, int a) {
        const long long x = ParseInt(key, s);
        if (x < 0) Fail(key, "must be >= 0");
        a < 0 ? r->SetUInt64(m, f, static_cast<uint64_t>(x)) : r->AddUInt64(m, f, static_cast<uint64_t>(x));
      });
      break;
    case pb::FieldDescriptor::CPPTYPE_BOOL:
      each([&](const std::string& s, int a) {
        if (s != "true" && s != "false") Fail(key, "'" + s + "' is not true or false");
        a < 0 ? r->SetBool(m, f, s == "true") : r->AddBool(m, f, s == "true");
      });
      break;
    case pb::FieldDescriptor::CPPTYPE_STRING:
      each([&](const std::string& s, int a) { a < 0 ? r->SetString(m, f, s) : r->AddString(m, f, s); });
      break;
    default:
      Fail(key, "cannot be set with --set (type not supported)");
  }
}

}  // namespace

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

namespace {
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

void ApplyOverride(config::Scenario* s, const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) Fail("--set " + assignment, "expected dotted.key=value");
  const std::string key = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  pb::Message* m = s;
  const std::vector<std::string> parts = Split(key, '.');
  for (size_t i = 0; i < parts.size(); ++i) {
    const pb::Descriptor* d = m->GetDescriptor();
    const pb::FieldDescriptor* f = d->FindFieldByName(parts[i]);
    if (!f) Fail(key, "unknown key '" + parts[i] + "' in " + d->name());
    const pb::Reflection* r = m->GetReflection();
    const bool last = i + 1 == parts.size();
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (last) Fail(key, "is a section, not a value");
      if (f->is_repeated()) {
        if (i + 1 >= parts.size()) Fail(key, "needs an index");
        const long long idx = ParseInt(key, parts[i + 1]);
        const int size = r->FieldSize(*m, f);
        if (idx < 0 || idx > size)
          Fail(key, "index " + parts[i + 1] + " out of range (have " + std::to_string(size) + ")");
        m = idx == size ? r->AddMessage(m, f) : r->MutableRepeatedMessage(m, f, static_cast<int>(idx));
        ++i;
        if (i + 1 == parts.size()) Fail(key, "is a section, not a value");
      } else {
        m = r->MutableMessage(m, f);
      }
      continue;
    }
    if (!last) Fail(key, "'" + parts[i] + "' is a value, not a section");
    SetScalar(m, f, key, value);
  }
}

// planner.law with "auto" resolved: info for the ensemble estimator (motion chosen for what the
// ensemble is unsure of; measured over the scenario family, docs/BENCHMARKS.md), ascend else.
std::string PlannerLaw(const config::Scenario& s) {
  const std::string& law = s.planner().law();
  if (law != "auto") return law;
  return s.estimator().kind() == "ensemble" ? "info" : "ascend";
}

// planner.dwell and rls.stationary_rows_only unless set: the paper's identifier takes rows where
// the formation held still, so it dwells every other step; the ensemble and the source model
// (fed raw readings) need no such rows, and
// moving every step sees more of the plume (advection.json seeds 1..8: v error per component
// at most 9 % of |v| without dwell, 20 % with it).
bool PlannerDwell(const config::Scenario& s) {
  return s.planner().has_dwell() ? s.planner().dwell() : s.estimator().kind() == "paper";
}
bool StationaryRowsOnly(const config::Scenario& s) {
  return s.rls().has_stationary_rows_only() ? s.rls().stationary_rows_only() : PlannerDwell(s);
}

std::string ScoreMask(const config::Scenario& s) {
  if (s.score().has_mask()) return s.score().mask();
  return s.field().kind() == "sensor_grid" ? "hull" : "all";
}

PdeFieldOptions PdeOptions(const config::Scenario& s) {
  const auto& f = s.field();
  PdeFieldOptions p;
  p.lx_m = s.domain().lx_m();
  p.ly_m = s.domain().ly_m();
  p.nx = f.nx();
  p.ny = f.ny();
  p.diffusivity_m2_s = f.diffusivity_m2_s();
  p.vx_m_s = f.vx_m_s();
  p.vy_m_s = f.vy_m_s();
  p.decay_1_s = f.decay_1_s();
  p.ambient = f.ambient();
  p.release_amplitude = f.release().amplitude();
  p.release_x_m = f.release().x_m();
  p.release_y_m = f.release().y_m();
  p.release_sigma_m = f.release().sigma_m();
  p.source.rate_per_s = f.source().rate_per_s();
  p.source.x_m = f.source().x_m();
  p.source.y_m = f.source().y_m();
  p.source.sigma_m = f.source().sigma_m();
  p.source.t_start_s = f.source().t_start_s();
  p.source.t_end_s = f.source().t_end_s();
  p.output_dt_s = s.time().ts_s();
  p.safety = f.safety();
  return p;
}

void ValidateScenario(const config::Scenario& s) {
  RequireFinite(s);
  RequireInRange(s);
  auto at_most = [](const std::string& k, double v, double hi, const std::string& why) {
    std::ostringstream m;
    m << std::setprecision(12) << "must be <= " << hi << " (" << why << "), got " << v;
    if (v > hi) Fail(k, m.str());
  };
  if (s.time().steps() < 1) Fail("time.steps", "must be >= 1");
  // Bounds that keep a run's memory and time bounded (README, "Scenario files").
  at_most("domain.lx_m", s.domain().lx_m(), kMaxDomainM, "a room-to-site-scale domain");
  at_most("domain.ly_m", s.domain().ly_m(), kMaxDomainM, "a room-to-site-scale domain");
  at_most("time.ts_s", s.time().ts_s(), kMaxTsS, "one hour per step");
  at_most("time.steps", s.time().steps(), kMaxSteps, "traces and maps grow with the steps");
  at_most("field.nx", s.field().nx(), kMaxGridNodes, "nodes per axis of the truth grid");
  at_most("field.ny", s.field().ny(), kMaxGridNodes, "nodes per axis of the truth grid");
  at_most("observer.nx", s.observer().nx(), kMaxGridNodes, "nodes per axis of the map");
  at_most("observer.ny", s.observer().ny(), kMaxGridNodes, "nodes per axis of the map");
  at_most("observer.substeps", s.observer().substeps(), kMaxSubsteps, "explicit sub-steps per step");
  const auto& f = s.field();
  if (f.kind() != "pde" && f.kind() != "puff" && f.kind() != "sensor_grid" && f.kind() != "netcdf")
    Fail("field.kind", "unknown kind '" + f.kind() + "' (known: pde, puff, sensor_grid, netcdf)");
  if (f.kind() == "netcdf" && f.netcdf().path().empty()) Fail("field.netcdf.path", "a netcdf field needs a file");
  if (f.kind() == "sensor_grid") {
    if (f.sensor_grid().csv().empty()) Fail("field.sensor_grid.csv", "a sensor_grid field needs a recording");
    if (f.sensor_grid().baseline_csv().empty() && !(f.sensor_grid().baseline_window_s() > 0))
      Fail("field.sensor_grid.baseline_csv", "give a baseline file or field.sensor_grid.baseline_window_s > 0");
  }
  if (f.kind() != "sensor_grid" && f.sensor_grid().holdout_size() > 0)
    Fail("field.sensor_grid.holdout", "holds out sensors of a recording: needs field.kind = sensor_grid");
  const std::string mask = ScoreMask(s);
  if (mask != "hull" && mask != "all") Fail("score.mask", "unknown mask '" + mask + "' (known: hull, all)");
  if (mask == "hull" && f.kind() != "sensor_grid")
    Fail("score.mask", "hull is the convex hull of a recording's sensors: needs field.kind = sensor_grid");
  if (f.nx() < 4 || f.ny() < 4) Fail("field.nx", "pde grid needs >= 4 nodes per axis");
  if (f.kind() == "pde") {
    // The truth's explicit scheme: its sub-steps per step bound a run's time (README, "Scenario files").
    const PdeFieldOptions p = PdeOptions(s);
    const double n = p.SubstepsNeeded();
    if (!(n <= PdeFieldOptions::kMaxSubsteps)) {
      std::ostringstream m;
      m << std::setprecision(3) << "the simulated truth needs " << n << " explicit sub-steps per step, more than "
        << PdeFieldOptions::kMaxSubsteps << " (D " << f.diffusivity_m2_s() << " m2/s, |v| "
        << std::hypot(f.vx_m_s(), f.vy_m_s()) << " m/s, decay " << f.decay_1_s() << " 1/s on a " << f.nx() << " x "
        << f.ny() << " grid, time.ts_s " << s.time().ts_s() << "): lower them or coarsen field.nx/ny";
      PdeFieldOptions diffusion_only = p;  // the key named is the term that alone needs too many
      diffusion_only.vx_m_s = diffusion_only.vy_m_s = diffusion_only.decay_1_s = 0;
      PdeFieldOptions decay_only = diffusion_only;
      decay_only.diffusivity_m2_s = 0;
      decay_only.decay_1_s = p.decay_1_s;
      const char* key = diffusion_only.SubstepsNeeded() > PdeFieldOptions::kMaxSubsteps ? "field.diffusivity_m2_s"
                        : decay_only.SubstepsNeeded() > PdeFieldOptions::kMaxSubsteps   ? "field.decay_1_s"
                                                                                        : "field.vx_m_s";
      Fail(key, m.str());
    }
  }
  // Terms.
  const auto terms = TermList(s);
  if (terms.size() > static_cast<size_t>(kMaxTerms)) Fail("model.terms", "at most 8 terms");
  for (size_t i = 0; i < terms.size(); ++i) {
    Term t;
    if (!ParseTerm(terms[i], &t)) {
      std::string known;
      for (const auto& n : TermNames()) known += (known.empty() ? "" : ", ") + n;
      Fail("model.terms[" + std::to_string(i) + "]", "unknown term '" + terms[i] + "' (known: " + known + ")");
    }
  }
  for (size_t i = 0; i < terms.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (terms[i] == terms[j])
        Fail("model.terms[" + std::to_string(i) + "]",
             "'" + terms[i] + "' is listed twice (its coefficient would be split between the copies)");
  for (int f = 0; f < s.formations_size(); ++f)
    if (s.formations(f).has_radius_m() && !(s.formations(f).radius_m() > 0))
      Fail("formations[" + std::to_string(f) + "].radius_m",
           "must be > 0, got " + std::to_string(s.formations(f).radius_m()));
  if (s.model().prior_mean_size() && static_cast<size_t>(s.model().prior_mean_size()) != terms.size())
    Fail("model.prior_mean", "needs one value per term");
  if (s.model().prior_std_size() && static_cast<size_t>(s.model().prior_std_size()) != terms.size())
    Fail("model.prior_std", "needs one value per term");
  // Fusion.
  const auto& fu = s.fusion();
  if (fu.mode() != "central" && fu.mode() != "consensus")
    Fail("fusion.mode", "unknown mode '" + fu.mode() + "' (known: central, consensus)");
  if (fu.consensus_iterations() < 1 || fu.consensus_iterations() > 100)
    Fail("fusion.consensus_iterations", "must be in [1, 100]");
  if (fu.mode() != "consensus" && fu.has_graph())
    Fail("fusion.graph",
         "is the consensus communication graph: needs fusion.mode = consensus (central fusion has no graph)");
  if (fu.smoother_lag() < 0 || fu.smoother_lag() > 100) Fail("fusion.smoother_lag", "must be in [0, 100]");
  // RLS.
  if (s.rls().warmup_steps() < 1) Fail("rls.warmup_steps", "must be >= 1");
  if (s.rls().robust_lag_rows() < 0 || s.rls().robust_lag_rows() > 1000)
    Fail("rls.robust_lag_rows", "must be in [0, 1000]");
  if (StationaryRowsOnly(s) && !PlannerDwell(s))
    Fail("rls.stationary_rows_only", "needs planner.dwell=true (without held steps the identifier gets no rows)");
  // Agent sensor.
  const auto& ag = s.agent();
  if (ag.sensor() != "sim" && ag.sensor() != "topic" && ag.sensor() != "k30")
    Fail("agent.sensor", "unknown sensor '" + ag.sensor() + "' (known: sim, topic, k30)");
  if (ag.sensor() == "k30" && ag.k30().device().empty())
    Fail("agent.k30.device", "the K30 sensor needs its serial device (e.g. /dev/ttyUSB0)");
  if (ag.pose() != "sim" && ag.pose() != "topic")
    Fail("agent.pose", "unknown pose source '" + ag.pose() + "' (known: sim, topic)");
  if (ag.motion() != "sim" && ag.motion() != "topic")
    Fail("agent.motion", "unknown motion '" + ag.motion() + "' (known: sim, topic)");
  if (ag.motion() == "topic" && ag.pose() != "topic")
    Fail("agent.motion", "topic needs agent.pose = topic (an agent that drives a robot must hear where it went)");
  for (const auto& [key, v] : {std::pair<const char*, std::string>{"agent.sensor", ag.sensor()},
                               {"agent.pose", ag.pose()},
                               {"agent.motion", ag.motion()}})
    if (v == "topic" && s.runtime().mode() != "realtime")
      Fail(key, "topic needs runtime.mode = realtime (a robot runs on the wall clock; lockstep has none)");
  // Observer.
  const auto& ob = s.observer();
  if (ob.nx() < 4 || ob.ny() < 4) Fail("observer.nx", "map grid needs >= 4 nodes per axis");
  if (ob.substeps() < 0) Fail("observer.substeps", "must be >= 0 (0 = automatic)");
  if (ob.injection() != "taylor" && ob.injection() != "value")
    Fail("observer.injection", "unknown '" + ob.injection() + "' (known: taylor, value)");
  // Planner.
  const auto& pl = s.planner();
  const std::string law = PlannerLaw(s);
  if (law != "ascend" && law != "descend" && law != "lawnmower" && law != "random_walk" && law != "info")
    Fail("planner.law", "unknown law '" + law + "' (known: auto, ascend, descend, lawnmower, random_walk, info)");
  if (law == "info" && s.estimator().kind() != "ensemble")
    Fail("planner.law", "info needs estimator.kind = ensemble (the ensemble's uncertainty chooses the path)");
  if (!(pl.random_walk_turn_rad() >= 0)) Fail("planner.random_walk_turn_rad", "must be >= 0");
  // Runtime.
  const auto& rt = s.runtime();
  if (rt.mode() != "lockstep" && rt.mode() != "realtime")
    Fail("runtime.mode", "unknown mode '" + rt.mode() + "' (known: lockstep, realtime)");
  if (rt.map_every() < 1) Fail("runtime.map_every", "must be >= 1");
  if (rt.rt_priority() < 0 || rt.rt_priority() > 99)
    Fail("runtime.rt_priority",
         "must be in [0, 99] (0 = the system's default scheduling), got " + std::to_string(rt.rt_priority()));
  if (s.output().snapshot_every() < 1) Fail("output.snapshot_every", "must be >= 1");
  // Estimator.
  const auto& es = s.estimator();
  if (es.kind() != "paper" && es.kind() != "ensemble" && es.kind() != "source")
    Fail("estimator.kind", "unknown kind '" + es.kind() + "' (known: paper, ensemble, source)");
  if (es.kind() == "source") {
    const auto& so = es.source();
    if (so.modes() < 4 || so.modes() > 1024) Fail("estimator.source.modes", "must be in [4, 1024]");
    if (!(so.d_initial_m2_s() >= 1e-5 && so.d_initial_m2_s() <= 0.05))
      Fail("estimator.source.d_initial_m2_s", "must be in [1e-5, 0.05] m^2/s");
    if (!(so.sigma_initial_m() >= 0.02) || !std::isfinite(so.sigma_initial_m()))
      Fail("estimator.source.sigma_initial_m", "must be >= 0.02 m");
    if (so.min_readings() < 8) Fail("estimator.source.min_readings", "must be >= 8");
    if (so.starts_per_axis() < 1 || so.starts_per_axis() > 64)
      Fail("estimator.source.starts_per_axis", "must be in [1, 64]");
    if (so.iterations_per_step() < 1 || so.iterations_per_step() > 100)
      Fail("estimator.source.iterations_per_step", "must be in [1, 100]");
    for (const auto& n : TermList(s))
      if (n != "lap" && n != "z_x" && n != "z_y" && n != "z")
        Fail("model.terms",
             "term '" + n + "' is not supported by estimator.kind = source (supported: lap, z_x, z_y, z)");
    const auto named = TermList(s);
    if (std::find(named.begin(), named.end(), "lap") == named.end())
      Fail("model.terms", "estimator.kind = source needs the term lap (a release spreads)");
    if (s.fusion().mode() == "consensus")
      Fail("estimator.kind", "source runs with fusion.mode = central (the consensus shares feed the paper pipeline)");
  }
  if (es.kind() == "ensemble") {
    const auto& en = es.ensemble();
    if (en.members() < 4 || en.members() > 10000) Fail("estimator.ensemble.members", "must be in [4, 10000]");
    if (en.nx() < 4 || en.ny() < 4 || en.nx() > 512 || en.ny() > 512)
      Fail("estimator.ensemble.nx", "ensemble grid needs 4 to 512 nodes per axis");
    if (en.blobs_max() < 0 || en.blobs_max() > 100) Fail("estimator.ensemble.blobs_max", "must be in [0, 100]");
    if (en.blob_amplitude_max() < en.blob_amplitude_min())
      Fail("estimator.ensemble.blob_amplitude_max", "must be >= blob_amplitude_min");
    if (en.blob_sigma_max_m() < en.blob_sigma_min_m())
      Fail("estimator.ensemble.blob_sigma_max_m", "must be >= blob_sigma_min_m");
    if (!(en.gate_sigma() >= 0) || !std::isfinite(en.gate_sigma()))
      Fail("estimator.ensemble.gate_sigma", "must be finite and >= 0");
    if (en.max_substeps() < 1 || en.max_substeps() > 100000)
      Fail("estimator.ensemble.max_substeps", "must be in [1, 100000]");
    for (const auto& n : TermList(s))
      if (n != "lap" && n != "z_x" && n != "z_y" && n != "z")
        Fail("model.terms",
             "term '" + n + "' is not supported by estimator.kind = ensemble (supported: lap, z_x, z_y, z)");
    if (s.fusion().mode() == "consensus")
      Fail("estimator.kind", "ensemble runs with fusion.mode = central (the consensus shares feed the paper pipeline)");
  }
  // Formations.
  const LoopOptions lo = ToLoopOptions(s);
  if (lo.formations.size() > static_cast<size_t>(kMaxScenarioFormations))
    Fail("formations", "at most " + std::to_string(kMaxScenarioFormations) +
                           " formations (each has its own Waypoint partition), got " +
                           std::to_string(lo.formations.size()));
  for (size_t i = 0; i < lo.formations.size(); ++i) {
    const std::string key = "formations[" + std::to_string(i) + "]";
    std::string why;
    if (!ValidateFormation(lo.formations[i].offsets, &why)) Fail(key + ".offsets", why);
    PlannerOptions po = lo.planner;
    po.formation_radius_m = FormationController(lo.formations[i].offsets).radius();
    if (!po.IsValid(&why)) Fail(key, why);
    if (po.max_step_m <= 0)
      Fail("planner.max_step_m",
           "the formation spin uses the whole speed budget: lower formations.spin_rad_per_step or raise "
           "agent.speed_m_s");
    const Eigen::Vector2d c = lo.formations[i].start_center;
    if (!(c.x() >= 0 && c.x() <= s.domain().lx_m() && c.y() >= 0 && c.y() <= s.domain().ly_m()))
      Fail(key + ".center_x_m", "initial centre outside the domain");
  }
  // The graph over each formation as resolved (a scenario without formations gets the default
  // one: found by fuzz_scenario, an unchecked graph there reached the filter).
  if (lo.consensus) {
    for (size_t f = 0; f < lo.formations.size(); ++f) {
      const int n = static_cast<int>(lo.formations[f].offsets.size());
      CommGraph g;
      std::string why;
      if (!CommGraph::Parse(lo.graph, n, &g, &why))
        Fail("fusion.graph", why + " (formation " + std::to_string(f) + ", agents 0.." + std::to_string(n - 1) + ")");
    }
  }
  std::string why;
  if (!lo.observer.IsValid(&why)) Fail(lo.observer.SubstepsStable() ? "observer" : "observer.substeps", why);
  if (!lo.kf.IsValid(&why)) Fail(lo.kf.sensor_noise_std > 0 ? "fusion" : "sensor.noise_std", why);
  if (!lo.rls.IsValid(lo.terms.size(), &why)) Fail("rls", why);
  if (lo.estimator == EstimatorKind::kEnsemble && !lo.ensemble.IsValid(&why)) Fail("estimator.ensemble", why);
  if (lo.estimator == EstimatorKind::kSource && !lo.source.IsValid(&why)) Fail("estimator.source", why);
  // Backstop: whatever the loop's own check refuses is refused here, before any program starts.
  if (!lo.IsValid(&why)) Fail("scenario", why);
}

config::Scenario LoadScenario(const std::string& path, const std::vector<std::string>& overrides) {
  config::Scenario s = LoadScenarioFile(path);
  for (const auto& o : overrides) ApplyOverride(&s, o);
  // Data files named in the scenario are relative to the scenario file.
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  auto* sg = s.mutable_field()->mutable_sensor_grid();
  if (!sg->csv().empty() && std::filesystem::path(sg->csv()).is_relative())
    sg->set_csv((dir / sg->csv()).lexically_normal().string());
  if (!sg->baseline_csv().empty() && std::filesystem::path(sg->baseline_csv()).is_relative())
    sg->set_baseline_csv((dir / sg->baseline_csv()).lexically_normal().string());
  auto* ncf = s.mutable_field()->mutable_netcdf();
  if (!ncf->path().empty() && std::filesystem::path(ncf->path()).is_relative())
    ncf->set_path((dir / ncf->path()).lexically_normal().string());
  auto* rt = s.mutable_runtime();
  if (!rt->security().empty() && std::filesystem::path(rt->security()).is_relative())
    rt->set_security((dir / rt->security()).lexically_normal().string());
  ValidateScenario(s);
  return s;
}

std::vector<std::string> TermList(const config::Scenario& s) {
  std::vector<std::string> t(s.model().terms().begin(), s.model().terms().end());
  if (t.empty()) t.push_back("lap");
  return t;
}

std::vector<Eigen::Vector2d> FormationOffsets(const config::Formation& f) {
  std::vector<Eigen::Vector2d> off;
  if (f.offsets_size() == 0) {
    const double a = f.radius_m();
    off = {{0, 0}, {a, 0}, {-0.5 * a, 0.5 * std::sqrt(3.0) * a}, {-0.5 * a, -0.5 * std::sqrt(3.0) * a}};
  } else {
    for (const auto& o : f.offsets()) off.emplace_back(o.x_m(), o.y_m());
    // Offsets are about the centroid: r_c = mean(r_i).
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    for (const auto& o : off) m += o;
    m /= static_cast<double>(off.size());
    for (auto& o : off) o -= m;
  }
  return off;
}

std::vector<double> TruthTheta(const config::Scenario& s) {
  const auto& f = s.field();
  std::vector<double> th;
  const bool known = f.has_truth_known() ? f.truth_known() : (f.kind() == "pde" || f.kind() == "puff");
  if (!known) return std::vector<double>(TermList(s).size(), std::numeric_limits<double>::quiet_NaN());
  for (const auto& name : TermList(s)) {
    double v = std::numeric_limits<double>::quiet_NaN();
    if (name == "lap") v = f.diffusivity_m2_s();
    else if (name == "z_x") v = -f.vx_m_s();
    else if (name == "z_y") v = -f.vy_m_s();
    else if (name == "z") v = -f.decay_1_s();
    else v = 0.0;  // nonlinear terms are absent from the simulated fields
    th.push_back(v);
  }
  return th;
}

LoopOptions ToLoopOptions(const config::Scenario& s) {
  LoopOptions o;
  o.ts_s = s.time().ts_s();
  o.steps = s.time().steps();
  o.seed = s.seed();
  o.agent_speed_m_s = s.agent().speed_m_s();
  o.sensor.noise_std = s.sensor().noise_std();
  o.sensor.saturation = s.sensor().saturation();
  o.terms.clear();
  for (const auto& n : TermList(s)) {
    Term t = Term::kLap;
    ParseTerm(n, &t);
    o.terms.push_back(t);
  }
  o.theta_truth = TruthTheta(s);
  std::vector<config::Formation> forms(s.formations().begin(), s.formations().end());
  if (forms.empty()) forms.emplace_back();
  double max_spin_speed = 0.0;
  for (const auto& f : forms) {
    FormationSpec fs;
    fs.start_center = Eigen::Vector2d(f.center_x_m(), f.center_y_m());
    fs.offsets = FormationOffsets(f);
    fs.spin_rad_per_step = f.spin_rad_per_step();
    max_spin_speed =
        std::max(max_spin_speed, std::abs(f.spin_rad_per_step()) * FormationController(fs.offsets).radius());
    o.formations.push_back(fs);
  }
  const auto& fu = s.fusion();
  o.kf.ts_s = o.ts_s;
  // The filter's reading noise: the sensor's, floored so a noise-free run stays well posed.
  o.kf.sensor_noise_std = std::max(s.sensor().noise_std(), 1.0);
  o.kf.q_z = fu.q_z();
  o.kf.q_grad = fu.q_grad();
  o.kf.q_grad_rel = fu.q_grad_rel();
  o.kf.q_hess = fu.q_hess();
  o.kf.q_hess_rel = fu.q_hess_rel();
  o.kf.q_zt = fu.q_zt();
  o.kf.q_zt_rel = fu.q_zt_rel();
  o.kf.q_gt = fu.q_gt();
  o.kf.gate_sigma = fu.gate_sigma();
  o.kf.smoother_lag = fu.smoother_lag();
  o.kf.init_std_z = fu.init_std_z();
  o.kf.init_std_grad = fu.init_std_grad();
  o.kf.init_std_hess = fu.init_std_hess();
  o.consensus = fu.mode() == "consensus";
  o.graph = fu.graph();
  o.consensus_iterations = fu.consensus_iterations();
  const auto& r = s.rls();
  o.rls.forgetting = r.forgetting();
  o.rls.bias_compensation = r.bias_compensation();
  o.rls.compensation = r.compensation();
  o.rls.weighted = r.weighted();
  o.rls.trapezoid = r.trapezoid();
  o.rls.warmup_steps = r.warmup_steps();
  o.rls.stationary_rows_only = StationaryRowsOnly(s);
  o.rls.robust_lag_rows = r.robust_lag_rows();
  o.rls.stationary_tolerance_m = r.stationary_tolerance_m();
  o.rls.prior_mean.assign(s.model().prior_mean().begin(), s.model().prior_mean().end());
  o.rls.prior_std.assign(s.model().prior_std().begin(), s.model().prior_std().end());
  const auto& ob = s.observer();
  o.observer.grid = GridGeometry::Spanning(s.domain().lx_m(), s.domain().ly_m(), ob.nx(), ob.ny());
  o.observer.ts_s = o.ts_s;
  o.observer.ambient = s.field().ambient();
  o.observer.substeps = ob.substeps();
  o.observer.safety = ob.safety();
  o.observer.max_diffusivity = ob.max_diffusivity();
  o.observer.kernel_radius_m = ob.kernel_radius_m();
  o.observer.gain = ob.gain();
  o.observer.taylor_injection = ob.injection() == "taylor";
  const auto& pl = s.planner();
  const std::string law = PlannerLaw(s);
  o.planner.law = law == "descend"       ? MotionLaw::kDescend
                  : law == "lawnmower"   ? MotionLaw::kLawnmower
                  : law == "random_walk" ? MotionLaw::kRandomWalk
                  : law == "info"        ? MotionLaw::kInfo
                                         : MotionLaw::kAscend;
  o.planner.random_walk_turn_rad = pl.random_walk_turn_rad();
  o.planner.info_reach_m = pl.info_reach_m();
  o.planner.gain_x = pl.gain_x();
  o.planner.gain_y = pl.gain_y();
  o.planner.max_step_m = pl.max_step_m() > 0 ? pl.max_step_m() : 0.9 * o.agent_speed_m_s * o.ts_s - max_spin_speed;
  o.planner.min_step_m = std::min(pl.min_step_m(), std::max(o.planner.max_step_m, 0.0));
  o.planner.lx_m = s.domain().lx_m();
  o.planner.ly_m = s.domain().ly_m();
  o.planner.margin_m = pl.margin_m();
  o.planner.lawnmower_spacing_m = pl.lawnmower_spacing_m();
  o.planner.dwell = PlannerDwell(s);
  const auto& es = s.estimator();
  o.estimator = es.kind() == "ensemble" ? EstimatorKind::kEnsemble
                : es.kind() == "source" ? EstimatorKind::kSource
                                        : EstimatorKind::kPaper;
  const auto& so = es.source();
  SourceOptions& src = o.source;
  src.domain = GridGeometry::Spanning(s.domain().lx_m(), s.domain().ly_m(), 4, 4);  // the walls
  src.ts_s = o.ts_s;
  src.ambient = s.field().ambient();
  src.terms = o.terms;
  src.modes = so.modes();
  src.d_initial_m2_s = so.d_initial_m2_s();
  src.sigma_initial_m = so.sigma_initial_m();
  src.min_readings = so.min_readings();
  src.starts_per_axis = so.starts_per_axis();
  src.starts_polished = std::min(src.starts_polished, src.starts_per_axis * src.starts_per_axis);
  src.iterations_per_step = so.iterations_per_step();
  src.misfit_chi2 = so.misfit_chi2();
  src.nonnegative = so.nonnegative();
  const auto& en = es.ensemble();
  EnsembleOptions& e = o.ensemble;
  e.grid = GridGeometry::Spanning(s.domain().lx_m(), s.domain().ly_m(), en.nx(), en.ny());
  e.ts_s = o.ts_s;
  e.ambient = s.field().ambient();
  e.members = en.members();
  e.seed = s.seed() ^ 0x5EED5EEDull;  // its own stream: the sensors' draws stay those of the paper runs
  e.terms = o.terms;
  e.d_median_m2_s = en.d_median_m2_s();
  e.d_log_std = en.d_log_std();
  e.v_std_m_s = en.v_std_m_s();
  e.decay_std_1_s = en.decay_std_1_s();
  e.d_log_floor = en.d_log_floor();
  e.v_floor_m_s = en.v_floor_m_s();
  e.max_diffusivity = ob.max_diffusivity();
  e.max_substeps = en.max_substeps();
  e.blobs_max = en.blobs_max();
  e.blob_amplitude_min = en.blob_amplitude_min();
  e.blob_amplitude_max = en.blob_amplitude_max();
  e.blob_sigma_min_m = en.blob_sigma_min_m();
  e.blob_sigma_max_m = en.blob_sigma_max_m();
  e.localisation_m = en.localisation_m();
  e.rtps_field = en.rtps_field();
  e.rtps_theta = en.rtps_theta();
  e.gate_sigma = en.gate_sigma();
  e.huber_sigma = en.huber_sigma();
  e.nonnegative = en.nonnegative();
  e.release_rate_std = en.release_rate_std();
  e.release_rate_walk = en.release_rate_walk();
  e.release_sigma_m = en.release_sigma_m();
  e.release_position_walk_m = en.release_position_walk_m();
  e.v_walk_m_s = en.v_walk_m_s();
  e.field_error_rel = en.field_error_rel();
  e.field_error_length_m = en.field_error_length_m();
  e.field_error_modes = en.field_error_modes();
  return o;
}

std::unique_ptr<FieldSource> MakeFieldSource(const config::Scenario& s) {
  const auto& f = s.field();
  if (f.kind() == "sensor_grid") {
    auto grid = std::make_unique<SensorGridField>(LoadSensorGrid(f.sensor_grid(), ScoreMask(s) == "hull"));
    // A run past the recording's end would score maps against its last frame held still.
    const double run_s = s.time().steps() * s.time().ts_s();
    if (run_s > grid->duration_s() + 1e-9)
      Fail("time.steps", std::to_string(s.time().steps()) + " steps of " + std::to_string(s.time().ts_s()) +
                             " s last " + std::to_string(run_s) + " s; the recording " + f.sensor_grid().csv() +
                             " lasts " + std::to_string(grid->duration_s()) + " s from field.sensor_grid.t0_s");
    return grid;
  }
  if (f.kind() == "netcdf") return std::make_unique<GriddedField>(LoadNetcdfField(f.netcdf(), f.ambient()));
  if (f.kind() == "puff") {
    PuffOptions p;
    p.amplitude = f.release().amplitude();
    p.x0_m = f.release().x_m();
    p.y0_m = f.release().y_m();
    p.sigma_m = f.release().sigma_m();
    p.diffusivity_m2_s = f.diffusivity_m2_s();
    p.vx_m_s = f.vx_m_s();
    p.vy_m_s = f.vy_m_s();
    p.decay_1_s = f.decay_1_s();
    p.ambient = f.ambient();
    return std::make_unique<AnalyticPuff>(p);
  }
  return std::make_unique<PdeField>(PdeOptions(s));
}

}  // namespace coplan
