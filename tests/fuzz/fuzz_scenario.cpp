// Fuzz target: a scenario's JSON, then "--set" overrides (one per line after a line "--").
// Documented failure: ConfigError (exit 2). Invariants: a scenario that validates converts into
// valid loop options, and its simulated truth (pde, puff) samples finite numbers.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "coplan/mission_config.hpp"

#include "fuzz_util.hpp"

namespace {
// The most work (sub-steps x nodes of one output step) of a simulated truth sampled here: the
// validation bounds a run's work, not to a fuzz input's milliseconds.
constexpr double kMaxProbeWork = 2e6;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace coplan;
  std::string json, sets;
  fuzz::Split(std::string(reinterpret_cast<const char*>(data), size), "\n--\n", &json, &sets);
  config::Scenario s;
  try {
    s = ParseScenarioJson(json, "fuzz.json");
    std::istringstream lines(sets);
    for (std::string line; std::getline(lines, line);)
      if (!line.empty()) ApplyOverride(&s, line);
    ValidateScenario(s);
  } catch (const ConfigError&) {
    return 0;
  }
  const LoopOptions lo = ToLoopOptions(s);
  std::string why;
  if (!lo.IsValid(&why)) {
    std::fprintf(stderr, "a validated scenario gave invalid loop options: %s\n", why.c_str());
    std::abort();
  }
  (void)TruthTheta(s);
  (void)PlannerLaw(s);
  const auto& f = s.field();
  if (f.kind() != "pde" && f.kind() != "puff") return 0;  // file-backed truths: their own targets
  auto truth = MakeFieldSource(s);
  if (auto* pde = dynamic_cast<PdeField*>(truth.get())) {
    if (static_cast<double>(pde->substeps_per_output()) * pde->geometry().size() > kMaxProbeWork) return 0;
  }
  fuzz::ProbeField(truth.get(), 0, s.domain().lx_m(), 0, s.domain().ly_m(), s.time().ts_s());
  return 0;
}
