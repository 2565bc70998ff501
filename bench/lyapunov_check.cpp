// Measures the Lyapunov function of the paper's Section V along whole noise-free runs:
//   V(k) = 1/2 (e(k)^2 + dTheta(k)' R^-1(k) dTheta(k)),  e = z-hat - z-bar at r_c^k, dTheta = Theta - Theta-hat
// (TraceRow::lyapunov, the truth theta known), and counts the steps where it rose. Prints JSON
// (stdout) for bench/report.py:
//   coplan-lyapunov-check [--steps N]
// The paper's proof concludes V(k+1) <= V(k); this program is the measurement that shows it does
// not hold for the scheme as printed (docs/NOTES.md has the derivation of why).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "coplan/closed_loop.hpp"
#include "coplan/mission_config.hpp"

namespace {

// A rise counts when it exceeds round-off of V itself (V spans 1e-2 .. 1e4 here).
constexpr double kRoundOffRel = 1e-9;

struct Case {
  const char* name;
  std::vector<std::string> sets;
};

struct Figures {
  int steps = 0, rises = 0, motion_positive = 0;
  int rises_error_term = 0, rises_parameter_term = 0;  // of 1/2 e^2 and of 1/2 dTheta' R^-1 dTheta
  double largest_rise = 0, v_first = 0, v_max = 0, v_last = 0;
};

Figures Measure(const std::vector<std::string>& sets) {
  const coplan::config::Scenario sc =
      coplan::LoadScenario(std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/default.json", sets);
  const coplan::LoopOptions lo = coplan::ToLoopOptions(sc);
  auto truth = coplan::MakeFieldSource(sc);
  coplan::ClosedLoop loop(lo, truth.get(), nullptr);
  Figures f;
  double prev = NAN, prev_e = NAN;
  loop.Run([&](const coplan::TraceRow& r) {
    const double v = r.lyapunov;
    if (f.steps == 0) f.v_first = v;
    if (std::isfinite(prev) && v - prev > kRoundOffRel * std::max(1.0, prev)) {
      ++f.rises;
      f.largest_rise = std::max(f.largest_rise, v - prev);
    }
    const double ve = 0.5 * r.error * r.error, vp = v - ve;
    if (std::isfinite(prev_e)) {
      if (ve - prev_e > kRoundOffRel * std::max(1.0, prev_e)) ++f.rises_error_term;
      const double prev_p = prev - prev_e;
      if (vp - prev_p > kRoundOffRel * std::max(1.0, prev_p)) ++f.rises_parameter_term;
    }
    prev_e = ve;
    if (r.lyapunov_motion > 0) ++f.motion_positive;
    f.v_max = std::max(f.v_max, v);
    f.v_last = v;
    prev = v;
    ++f.steps;
  });
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  std::string steps;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--steps") && i + 1 < argc) {
      steps = argv[++i];
    } else {
      std::fprintf(stderr, "usage: coplan-lyapunov-check [--steps N]\n");
      return 2;
    }
  }
  const std::vector<Case> cases = {
      // Eq. (11) as printed: r^{k+1} = r^k - K e e_r every step, no dwell, no never-stall floor.
      {"paper_law",
       {"planner.law=descend", "planner.dwell=false", "rls.stationary_rows_only=false", "planner.min_step_m=0"}},
      // The same with the identifier of eq. (8): plain RLS on the Euler row (7), no weights, no correction.
      {"paper_law_plain_rls",
       {"planner.law=descend", "planner.dwell=false", "rls.stationary_rows_only=false", "planner.min_step_m=0",
        "rls.bias_compensation=false", "rls.weighted=false", "rls.trapezoid=false"}},
      // The shipped law: ascend with dwell (moves every other step).
      {"shipped_law", {}},
  };
  std::printf("{\n");
  for (size_t c = 0; c < cases.size(); ++c) {
    std::vector<std::string> sets = cases[c].sets;
    sets.push_back("sensor.noise_std=0");
    if (!steps.empty()) sets.push_back("time.steps=" + steps);
    Figures f;
    try {
      f = Measure(sets);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "coplan-lyapunov-check: %s\n", e.what());
      return 2;
    }
    std::printf(
        "  \"%s\": {\"steps\": %d, \"rises\": %d, \"largest_rise\": %.6g, \"v_first\": %.6g, \"v_max\": %.6g, "
        "\"v_last\": %.6g, \"motion_term_positive\": %d, \"rises_error_term\": %d, \"rises_parameter_term\": %d}%s\n",
        cases[c].name, f.steps, f.rises, f.largest_rise, f.v_first, f.v_max, f.v_last, f.motion_positive,
        f.rises_error_term, f.rises_parameter_term, c + 1 < cases.size() ? "," : "");
    std::fprintf(stderr,
                 "%s: V rose on %d of %d steps (largest rise %.4g; V %.4g -> max %.4g -> %.4g); motion term > 0 on %d; "
                 "e^2/2 rose on %d, the parameter term on %d\n",
                 cases[c].name, f.rises, f.steps, f.largest_rise, f.v_first, f.v_max, f.v_last, f.motion_positive,
                 f.rises_error_term, f.rises_parameter_term);
  }
  std::printf("}\n");
  return 0;
}
