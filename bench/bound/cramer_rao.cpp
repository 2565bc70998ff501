// coplan-bound: the Cramer-Rao bound of what a run's readings can tell of its truth's unknowns,
// whatever the estimator (common/core fisher.hpp). The readings are the run's own: each agent's
// position at every step (DIR/map.nc agent_x, agent_y at step_time), noise sensor.noise_std. The
// unknowns are those an estimator of the scenario does not know: D (as log D), v when the
// scenario identifies it (each leg of a wind that turns), a puff's amplitude (log), place and
// width, and each leak's rate (log), place, width, start and end when within the run. The
// sensitivities are central differences of the scenario's own truth solver (one-sided where a
// start or end time meets 0 or the run's end). Prints JSON on stdout:
//   coplan-bound --config FILE [--set KEY=VALUE ...] --run DIR
//   {"readings": N, "noise_std": s, "rank": r, "parameters": [{"name", "value", "std"}, ...],
//    "d_rel": std of D / D, "v_rms_m_s": RMS |v err| at best (the last leg), "v_rel": that / |v|,
//    "source_place_m": RMS place error at best of the first leak, "source_rate_rel", "source_start_s"}
// A bound of +inf (printed as null) means the readings cannot tell the parameter at all.
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <ncDim.h>
#include <ncFile.h>
#include <ncVar.h>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "coplan/field_config.hpp"
#include "coplan/fisher.hpp"
#include "coplan/mission_config.hpp"
#include "coplan/process.hpp"
#include "coplan/scenario_defaults.hpp"

namespace coplan {
namespace {

struct Reading {
  double x, y, t;
};

// A parameter the estimator does not know: its value, its finite-difference step, whether the
// bound is of its log (relative), and how to set it in a copy of the scenario.
struct Unknown {
  std::string name;
  double value, step;
  bool relative;
  std::function<void(config::Scenario*, double)> set;
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
};

// Relative steps of the logs, metres of a place, seconds of a switch (the truth's own step), m/s.
constexpr double kLogStep = 1e-3, kPlaceStep = 1e-3, kTimeStep = 0.5, kSpeedStep = 1e-5;

std::vector<Reading> RunReadings(const std::string& dir) {
  const std::string path = dir + "/map.nc";
  try {
    netCDF::NcFile f(path, netCDF::NcFile::read);
    const netCDF::NcVar ax = f.getVar("agent_x"), ay = f.getVar("agent_y"), st = f.getVar("step_time");
    if (ax.isNull() || ay.isNull() || st.isNull())
      throw InputError(path + ": no agent_x, agent_y or step_time (not a coplan map.nc)");
    const size_t steps = ax.getDim(0).getSize(), agents = ax.getDim(1).getSize();
    std::vector<double> x(steps * agents), y(steps * agents), t(steps);
    ax.getVar(x.data());
    ay.getVar(y.data());
    st.getVar(t.data());
    std::vector<Reading> r;
    for (size_t k = 0; k < steps; ++k)
      for (size_t a = 0; a < agents; ++a)
        if (std::isfinite(x[k * agents + a]) && std::isfinite(y[k * agents + a]))
          r.push_back({x[k * agents + a], y[k * agents + a], t[k]});
    return r;
  } catch (const netCDF::exceptions::NcException& e) {
    throw InputError(path + ": cannot read: " + e.what());
  }
}

void AddSource(const config::Source& s, const std::string& key, double run_end,
               const std::function<config::Source*(config::Scenario*)>& at, std::vector<Unknown>* u) {
  if (!(s.rate_per_s() > 0)) return;
  u->push_back({key + ".rate_per_s", s.rate_per_s(), kLogStep, true,
                [at](config::Scenario* c, double v) { at(c)->set_rate_per_s(v); }});
  u->push_back({key + ".x_m", s.x_m(), kPlaceStep, false, [at](config::Scenario* c, double v) { at(c)->set_x_m(v); }});
  u->push_back({key + ".y_m", s.y_m(), kPlaceStep, false, [at](config::Scenario* c, double v) { at(c)->set_y_m(v); }});
  u->push_back(
      {key + ".sigma_m", s.sigma_m(), kLogStep, true, [at](config::Scenario* c, double v) { at(c)->set_sigma_m(v); }});
  Unknown start{key + ".t_start_s", s.t_start_s(), kTimeStep, false,
                [at](config::Scenario* c, double v) { at(c)->set_t_start_s(v); }};
  start.lo = 0;
  start.hi = std::min(s.t_end_s(), run_end);
  u->push_back(start);
  if (s.t_end_s() < run_end) {
    Unknown end{key + ".t_end_s", s.t_end_s(), kTimeStep, false,
                [at](config::Scenario* c, double v) { at(c)->set_t_end_s(v); }};
    end.lo = s.t_start_s();
    end.hi = run_end;
    u->push_back(end);
  }
}

std::vector<Unknown> Unknowns(const config::Scenario& sc, double run_end) {
  const config::Field& f = sc.field();
  std::vector<Unknown> u;
  u.push_back({"field.diffusivity_m2_s", f.diffusivity_m2_s(), kLogStep, true,
               [](config::Scenario* c, double v) { c->mutable_field()->set_diffusivity_m2_s(v); }});
  const std::vector<std::string> terms = TermList(sc);
  const bool adv = std::find(terms.begin(), terms.end(), "z_x") != terms.end() ||
                   std::find(terms.begin(), terms.end(), "z_y") != terms.end();
  if (adv) {
    u.push_back({"field.vx_m_s", f.vx_m_s(), kSpeedStep, false,
                 [](config::Scenario* c, double v) { c->mutable_field()->set_vx_m_s(v); }});
    u.push_back({"field.vy_m_s", f.vy_m_s(), kSpeedStep, false,
                 [](config::Scenario* c, double v) { c->mutable_field()->set_vy_m_s(v); }});
    for (int i = 0; i < f.wind_size(); ++i) {
      if (f.wind(i).t_s() >= run_end) continue;
      const std::string key = "field.wind." + std::to_string(i);
      u.push_back({key + ".vx_m_s", f.wind(i).vx_m_s(), kSpeedStep, false,
                   [i](config::Scenario* c, double v) { c->mutable_field()->mutable_wind(i)->set_vx_m_s(v); }});
      u.push_back({key + ".vy_m_s", f.wind(i).vy_m_s(), kSpeedStep, false,
                   [i](config::Scenario* c, double v) { c->mutable_field()->mutable_wind(i)->set_vy_m_s(v); }});
    }
  }
  if (f.release().amplitude() > 0) {
    u.push_back({"field.release.amplitude", f.release().amplitude(), kLogStep, true,
                 [](config::Scenario* c, double v) { c->mutable_field()->mutable_release()->set_amplitude(v); }});
    u.push_back({"field.release.x_m", f.release().x_m(), kPlaceStep, false,
                 [](config::Scenario* c, double v) { c->mutable_field()->mutable_release()->set_x_m(v); }});
    u.push_back({"field.release.y_m", f.release().y_m(), kPlaceStep, false,
                 [](config::Scenario* c, double v) { c->mutable_field()->mutable_release()->set_y_m(v); }});
    u.push_back({"field.release.sigma_m", f.release().sigma_m(), kLogStep, true,
                 [](config::Scenario* c, double v) { c->mutable_field()->mutable_release()->set_sigma_m(v); }});
  }
  AddSource(
      f.source(), "field.source", run_end, [](config::Scenario* c) { return c->mutable_field()->mutable_source(); },
      &u);
  for (int i = 0; i < f.sources_size(); ++i)
    AddSource(
        f.sources(i), "field.sources." + std::to_string(i), run_end,
        [i](config::Scenario* c) { return c->mutable_field()->mutable_sources(i); }, &u);
  return u;
}

std::vector<double> Sampled(const config::Scenario& sc, const std::vector<Reading>& readings) {
  auto truth = MakeFieldSource(sc);
  std::vector<double> z(readings.size());
  for (size_t k = 0; k < readings.size(); ++k) z[k] = truth->Sample(readings[k].x, readings[k].y, readings[k].t).z;
  return z;
}

std::string Number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

double Rms2(const FisherBound& b, int i, int j) {
  return i < 0 || j < 0 ? NAN : std::sqrt(b.covariance(i, i) + b.covariance(j, j));
}

int RunBound(const std::string& config, const std::vector<std::string>& sets, const std::string& dir) {
  const config::Scenario sc = LoadScenario(config, sets);
  if (sc.field().kind() != "pde" && sc.field().kind() != "puff")
    throw InputError(config + ": field.kind " + sc.field().kind() + ": a bound needs a simulated truth (pde, puff)");
  const std::vector<Reading> readings = RunReadings(dir);
  if (readings.empty()) throw InputError(dir + "/map.nc: no agent positions");
  const double run_end = readings.back().t;
  const double noise = sc.sensor().noise_std();
  if (!(noise > 0)) throw InputError(config + ": sensor.noise_std: a bound needs noise > 0");
  const std::vector<Unknown> u = Unknowns(sc, run_end);
  Eigen::MatrixXd j(readings.size(), u.size());
  for (size_t p = 0; p < u.size(); ++p) {
    const double h = u[p].relative ? u[p].step * u[p].value : u[p].step;
    const double up = std::min(u[p].value + h, u[p].hi), down = std::max(u[p].value - h, u[p].lo);
    config::Scenario a = sc, b = sc;
    u[p].set(&a, up);
    u[p].set(&b, down);
    const std::vector<double> za = Sampled(a, readings), zb = Sampled(b, readings);
    // Per unit of the parameter, or of its log when relative.
    const double du = u[p].relative ? std::log(up / down) : up - down;
    for (size_t k = 0; k < readings.size(); ++k) j(k, p) = (za[k] - zb[k]) / du / noise;
  }
  const FisherBound b = CramerRao(j);
  auto index = [&](const std::string& n) {
    for (size_t p = 0; p < u.size(); ++p)
      if (u[p].name == n) return static_cast<int>(p);
    return -1;
  };
  std::ostringstream o;
  o << "{\"readings\": " << readings.size() << ", \"noise_std\": " << Number(noise) << ", \"rank\": " << b.rank
    << ", \"parameters\": [";
  for (size_t p = 0; p < u.size(); ++p)
    o << (p ? ", " : "") << "{\"name\": \"" << u[p].name << "\", \"value\": " << Number(u[p].value)
      << ", \"std\": " << Number(u[p].relative ? b.stdev(p) * u[p].value : b.stdev(p)) << "}";
  o << "], \"d_rel\": " << Number(b.stdev(0));
  const config::Field& f = sc.field();
  std::string vx = "field.vx_m_s", vy = "field.vy_m_s";
  double speed = std::hypot(f.vx_m_s(), f.vy_m_s());
  for (int i = f.wind_size() - 1; i >= 0; --i)
    if (index("field.wind." + std::to_string(i) + ".vx_m_s") >= 0) {
      vx = "field.wind." + std::to_string(i) + ".vx_m_s";
      vy = "field.wind." + std::to_string(i) + ".vy_m_s";
      speed = std::hypot(f.wind(i).vx_m_s(), f.wind(i).vy_m_s());
      break;
    }
  if (index(vx) >= 0)
    o << ", \"v_rms_m_s\": " << Number(Rms2(b, index(vx), index(vy)))
      << ", \"v_rel\": " << Number(Rms2(b, index(vx), index(vy)) / speed);
  const std::string leak = index("field.source.x_m") >= 0 ? "field.source" : "field.sources.0";
  if (index(leak + ".x_m") >= 0)
    o << ", \"source_place_m\": " << Number(Rms2(b, index(leak + ".x_m"), index(leak + ".y_m")))
      << ", \"source_rate_rel\": " << Number(b.stdev(index(leak + ".rate_per_s")))
      << ", \"source_start_s\": " << Number(b.stdev(index(leak + ".t_start_s")));
  std::cout << o.str() << "}\n";
  return kExitOk;
}

}  // namespace
}  // namespace coplan

int main(int argc, char** argv) {
  CLI::App app{"The Cramer-Rao bound of a run's unknowns from its own readings (JSON on stdout)", "coplan-bound"};
  std::string config, dir;
  std::vector<std::string> sets;
  app.add_option("--config", config, "the run's scenario JSON file")->required()->check(CLI::ExistingFile);
  app.add_option("--set", sets, "the run's overrides: dotted.key=value (repeatable)");
  app.add_option("--run", dir, "the run's output directory (its map.nc)")->required()->check(CLI::ExistingDirectory);
  return coplan::RunMain(app, argc, argv, [&] { return coplan::RunBound(config, sets, dir); });
}
