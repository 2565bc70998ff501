#include "coplan/field_config.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "coplan/grid.hpp"
#include "coplan/gridded_field.hpp"
#include "coplan/netcdf_field.hpp"
#include "coplan/scenario.hpp"
#include "coplan/scenario_defaults.hpp"
#include "coplan/sensor_grid_csv.hpp"
#include "coplan/sensor_grid_field.hpp"

namespace coplan {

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
  for (const config::Source& q : f.sources())
    p.more_sources.push_back({q.rate_per_s(), q.x_m(), q.y_m(), q.sigma_m(), q.t_start_s(), q.t_end_s()});
  for (const config::WindChange& w : f.wind()) p.wind.push_back({w.t_s(), w.vx_m_s(), w.vy_m_s()});
  p.output_dt_s = s.time().ts_s();
  p.safety = f.safety();
  return p;
}

ExactFieldOptions ExactOptions(const config::Scenario& s) {
  const PdeFieldOptions p = PdeOptions(s);
  ExactFieldOptions e;
  e.lx_m = p.lx_m;
  e.ly_m = p.ly_m;
  e.diffusivity_m2_s = p.diffusivity_m2_s;
  e.vx_m_s = p.vx_m_s;
  e.vy_m_s = p.vy_m_s;
  e.decay_1_s = p.decay_1_s;
  e.ambient = p.ambient;
  if (p.release_amplitude != 0)
    e.releases.push_back({p.release_amplitude, p.release_x_m, p.release_y_m, p.release_sigma_m});
  if (p.source.rate_per_s != 0) e.sources.push_back(p.source);
  for (const ContinuousSource& q : p.more_sources)
    if (q.rate_per_s != 0) e.sources.push_back(q);
  return e;
}

bool FiniteDifferenceTruth(const config::Scenario& s) {
  const auto& f = s.field();
  if (f.kind() != "pde") return false;
  if (f.solver() != "auto") return f.solver() == "finite_difference";
  return f.wind_size() > 0 || !ExactOptions(s).Applies(nullptr);
}

double SimulatedReadingBound(const config::Scenario& s) {
  const auto& f = s.field();
  if (s.agent().sensor() != "sim" || (f.kind() != "pde" && f.kind() != "puff")) return 0.0;
  double bound = std::abs(f.ambient()) + f.release().amplitude();
  if (f.kind() == "pde") {
    const double run_s = s.time().steps() * s.time().ts_s();
    std::vector<const config::Source*> sources = {&f.source()};
    for (const config::Source& q : f.sources()) sources.push_back(&q);
    for (const config::Source* q : sources)
      bound += q->rate_per_s() * std::max(0.0, std::min(q->t_end_s(), run_s) - std::max(q->t_start_s(), 0.0));
  }
  return bound;
}

std::string DescribeTruth(const config::Scenario& s) {
  const auto& f = s.field();
  if (f.kind() != "pde") return f.kind();
  std::ostringstream m;
  if (FiniteDifferenceTruth(s)) {
    m << "pde, finite differences on " << f.nx() << " x " << f.ny() << " nodes (" << PdeOptions(s).Substeps()
      << " sub-steps per step)";
  } else {
    const ExactFieldOptions e = ExactOptions(s);
    m << "pde, exact series (" << e.ModesX() << " x " << e.ModesY() << " sine modes)";
  }
  return m.str();
}

namespace {

// A gridded truth must cover the domain and the run's time, as a recording must (a point off its
// grid or a time past its last frame would be read as the nearest node or the last frame held).
void RequireTruthCoversTheRun(const config::Scenario& s, const GriddedFieldOptions& o) {
  const std::string& path = s.field().netcdf().path();
  const double lx = s.domain().lx_m(), ly = s.domain().ly_m(), tol = 1e-9 * std::max({1.0, lx, ly});
  const double x1 = o.grid.x(o.grid.nx - 1), y1 = o.grid.y(o.grid.ny - 1);
  if (o.grid.x0 > tol || o.grid.y0 > tol || x1 < lx - tol || y1 < ly - tol) {
    std::ostringstream m;
    m << path << ": its grid [" << o.grid.x0 << ", " << x1 << "] x [" << o.grid.y0 << ", " << y1
      << "] m does not cover the domain [0, " << lx << "] x [0, " << ly << "] m";
    FailKey("field.netcdf.path", m.str());
  }
  const double run_s = s.time().steps() * s.time().ts_s();
  if (o.times.front() > 1e-9 || o.times.back() < run_s - 1e-9) {
    std::ostringstream m;
    m << s.time().steps() << " steps of " << s.time().ts_s() << " s run from 0 to " << run_s << " s; the truth " << path
      << " holds " << o.times.front() << " to " << o.times.back() << " s";
    FailKey("time.steps", m.str());
  }
}

// A recording's sensors (offset into the domain frame) lie in the domain, or within 10 % of its
// larger side of it: a grid placed far off (a wrong offset, a file of another site) would give a
// truth the agents never reach, extrapolated.
void RequireSensorsInTheDomain(const config::Scenario& s, const SensorGridOptions& o) {
  const double lx = s.domain().lx_m(), ly = s.domain().ly_m(), margin = 0.1 * std::max(lx, ly);
  std::vector<Eigen::Vector2d> all = o.positions;
  all.insert(all.end(), o.holdout_positions.begin(), o.holdout_positions.end());
  for (const Eigen::Vector2d& p : all)
    if (!(p.x() >= -margin && p.x() <= lx + margin && p.y() >= -margin && p.y() <= ly + margin)) {
      std::ostringstream m;
      m << s.field().sensor_grid().csv() << ": a sensor at (" << p.x() << ", " << p.y()
        << ") m in the domain frame (after field.sensor_grid.offset_x_m, offset_y_m) lies outside the domain [0, " << lx
        << "] x [0, " << ly << "] m and its 10 % margin";
      FailKey("field.sensor_grid.csv", m.str());
    }
}

}  // namespace

std::unique_ptr<FieldSource> MakeFieldSource(const config::Scenario& s) {
  const auto& f = s.field();
  if (f.kind() == "sensor_grid") {
    const SensorGridOptions o = LoadSensorGrid(f.sensor_grid(), ScoreMask(s) == "hull");
    RequireSensorsInTheDomain(s, o);
    auto grid = std::make_unique<SensorGridField>(o);
    // A run past the recording's end would score maps against its last frame held still.
    const double run_s = s.time().steps() * s.time().ts_s();
    if (run_s > grid->duration_s() + 1e-9)
      FailKey("time.steps", std::to_string(s.time().steps()) + " steps of " + std::to_string(s.time().ts_s()) +
                                " s last " + std::to_string(run_s) + " s; the recording " + f.sensor_grid().csv() +
                                " lasts " + std::to_string(grid->duration_s()) + " s from field.sensor_grid.t0_s");
    return grid;
  }
  if (f.kind() == "netcdf") {
    GriddedFieldOptions o = LoadNetcdfField(f.netcdf(), f.ambient());
    RequireTruthCoversTheRun(s, o);
    return std::make_unique<GriddedField>(std::move(o));
  }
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
  if (!FiniteDifferenceTruth(s)) return std::make_unique<ExactField>(ExactOptions(s));
  return std::make_unique<PdeField>(PdeOptions(s));
}

namespace {

// The simulated truth's explicit scheme: its sub-steps per step bound a run's time. The key named
// is the term that alone needs too many.
void ValidatePdeSubsteps(const config::Scenario& s) {
  const auto& f = s.field();
  const PdeFieldOptions p = PdeOptions(s);
  const double n = p.SubstepsNeeded();
  if (n <= PdeFieldOptions::kMaxSubsteps) return;
  std::ostringstream m;
  m << std::setprecision(3) << "the simulated truth needs " << n << " explicit sub-steps per step, more than "
    << PdeFieldOptions::kMaxSubsteps << " (D " << f.diffusivity_m2_s() << " m2/s, |v| "
    << std::hypot(f.vx_m_s(), f.vy_m_s()) << " m/s, decay " << f.decay_1_s() << " 1/s on a " << f.nx() << " x "
    << f.ny() << " grid, time.ts_s " << s.time().ts_s() << "): lower them or coarsen field.nx/ny";
  PdeFieldOptions diffusion_only = p;
  diffusion_only.vx_m_s = diffusion_only.vy_m_s = diffusion_only.decay_1_s = 0;
  PdeFieldOptions decay_only = diffusion_only;
  decay_only.diffusivity_m2_s = 0;
  decay_only.decay_1_s = p.decay_1_s;
  const char* key = diffusion_only.SubstepsNeeded() > PdeFieldOptions::kMaxSubsteps ? "field.diffusivity_m2_s"
                    : decay_only.SubstepsNeeded() > PdeFieldOptions::kMaxSubsteps   ? "field.decay_1_s"
                                                                                    : "field.vx_m_s";
  FailKey(key, m.str());
}

// The cost check (kMaxNodeUpdatesPerStep): grid nodes times the sub-steps the scheme takes.
void ValidatePdeCost(const config::Scenario& s) {
  const auto& f = s.field();
  const double updates = static_cast<double>(f.nx()) * f.ny() * PdeOptions(s).SubstepsNeeded();
  if (updates <= kMaxNodeUpdatesPerStep) return;
  std::ostringstream m;
  m << std::setprecision(3) << "the simulated truth (finite differences) would take " << updates
    << " grid-node updates per step (" << f.nx() << " x " << f.ny() << " nodes x " << PdeOptions(s).SubstepsNeeded()
    << " sub-steps for D " << f.diffusivity_m2_s() << " m2/s and time.ts_s " << s.time().ts_s()
    << "), more than the budget of " << kMaxNodeUpdatesPerStep
    << " (about 2 s per step): coarsen field.nx/ny, or lower field.diffusivity_m2_s or time.ts_s";
  FailKey("field.nx, field.ny", m.str());
}

// The simulated truth's central differences for advection are stable only with diffusion enough
// for them (a cell Peclet number |v| h / D of at most 2; with D = 0 they are never stable): a
// truth that breaks it blows up, or rings below ambient, in silence.
void ValidatePdeAdvection(const config::Scenario& s) {
  const auto& f = s.field();
  const GridGeometry g = GridGeometry::Spanning(s.domain().lx_m(), s.domain().ly_m(), f.nx(), f.ny());
  // v before any change, then each change of field.wind: every one must be stable.
  std::vector<std::pair<std::string, Eigen::Vector2d>> winds = {
      {"field.vx_m_s, field.vy_m_s", {f.vx_m_s(), f.vy_m_s()}}};
  for (int i = 0; i < f.wind_size(); ++i)
    winds.push_back({"field.wind[" + std::to_string(i) + "].vx_m_s, vy_m_s", {f.wind(i).vx_m_s(), f.wind(i).vy_m_s()}});
  for (const auto& [keys, v] : winds) {
    ModelOperator op;
    op.terms = {Term::kZx, Term::kZy};
    op.theta = {-v.x(), -v.y()};
    const double d_min = MinStableDiffusivity(g, op);
    if (d_min == 0 || f.diffusivity_m2_s() >= d_min) continue;
    std::ostringstream m;
    m << std::setprecision(3) << "the finite-difference truth's advection (|v| " << v.norm() << " m/s from " << keys
      << " on a " << std::min(g.dx, g.dy) << " m grid) is stable only with D >= |v| h / 2 = " << d_min << " m2/s, got "
      << f.diffusivity_m2_s() << ": raise it, lower |v| or refine field.nx/ny";
    FailKey("field.diffusivity_m2_s", m.str());
  }
}

// The simulated truth's releases, sources and wind: a release or source lies in the domain (a
// truth centred off it is a field the agents never meet: its relative score is the ratio of two
// near-zero numbers), its amount is 0 (none) or enough for a sensor, something is released, the
// lists are bounded and the wind's changes come in time order.
void ValidateReleasesAndSources(const config::Scenario& s) {
  const auto& f = s.field();
  const double lx = s.domain().lx_m(), ly = s.domain().ly_m();
  // Names the coordinate that is out, and the domain's keys (a domain too small is the other cause).
  auto require_inside = [&](const std::string& key, const char* what, double x, double y) {
    const bool x_in = x >= 0 && x <= lx, y_in = y >= 0 && y <= ly;
    if (x_in && y_in) return;
    std::ostringstream m;
    m << "the " << what << " at (" << x << ", " << y << ") m lies outside the domain [0, " << lx << "] x [0, " << ly
      << "] m (domain.lx_m, domain.ly_m)";
    FailKey(key + (x_in ? ".y_m" : ".x_m"), m.str());
  };
  // 0 is none; a positive amount below 1e-6 field units is below any sensor (and every step of its
  // truth counts as empty, with no relative score).
  constexpr double kLeastAmount = 1e-6;
  constexpr int kMaxListed = 16;
  auto require_amount = [&](const std::string& key, double v, const char* unit) {
    if (v > 0 && v < kLeastAmount)
      FailKey(key, "must be 0 (none) or at least 1e-6 " + std::string(unit) + ", got " + std::to_string(v));
  };
  require_amount("field.release.amplitude", f.release().amplitude(), "field units");
  if (f.release().amplitude() > 0) require_inside("field.release", "release", f.release().x_m(), f.release().y_m());
  bool emits = false;
  if (f.kind() == "pde") {
    std::vector<std::pair<std::string, const config::Source*>> sources = {{"field.source", &f.source()}};
    for (int i = 0; i < f.sources_size(); ++i)
      sources.push_back({"field.sources[" + std::to_string(i) + "]", &f.sources(i)});
    for (const auto& [key, q] : sources) {
      require_amount(key + ".rate_per_s", q->rate_per_s(), "field units per s");
      if (q->rate_per_s() > 0) require_inside(key, "source", q->x_m(), q->y_m());
      emits |= q->rate_per_s() > 0;
    }
  } else if (f.sources_size() > 0 || f.wind_size() > 0) {
    FailKey(f.sources_size() > 0 ? "field.sources" : "field.wind", "needs field.kind = pde (a simulated truth)");
  }
  if (f.sources_size() > kMaxListed) FailKey("field.sources", "at most 16 sources");
  if (f.wind_size() > kMaxListed) FailKey("field.wind", "at most 16 changes of v");
  for (int i = 1; i < f.wind_size(); ++i)
    if (!(f.wind(i).t_s() > f.wind(i - 1).t_s()))
      FailKey("field.wind[" + std::to_string(i) + "].t_s", "the changes of v come by increasing t_s");
  // A simulated truth with nothing released has no excess to map: every relative score would be
  // 0 / 0.
  if (f.release().amplitude() == 0 && !emits)
    FailKey("field.release.amplitude",
            "is 0 and no source emits (field.source.rate_per_s 0, no field.sources): the truth is ambient "
            "everywhere, nothing to map");
}

}  // namespace

void ValidateField(const config::Scenario& s) {
  const auto& f = s.field();
  if (f.kind() == "netcdf" && f.netcdf().path().empty()) FailKey("field.netcdf.path", "a netcdf field needs a file");
  if (f.kind() == "sensor_grid") {
    if (f.sensor_grid().csv().empty()) FailKey("field.sensor_grid.csv", "a sensor_grid field needs a recording");
    if (f.sensor_grid().baseline_csv().empty() && !(f.sensor_grid().baseline_window_s() > 0))
      FailKey("field.sensor_grid.baseline_csv", "give a baseline file or field.sensor_grid.baseline_window_s > 0");
  }
  if (f.kind() != "sensor_grid" && f.sensor_grid().holdout_size() > 0)
    FailKey("field.sensor_grid.holdout", "holds out sensors of a recording: needs field.kind = sensor_grid");
  if (ScoreMask(s) == "hull" && f.kind() != "sensor_grid")
    FailKey("score.mask", "hull is the convex hull of a recording's sensors: needs field.kind = sensor_grid");
  std::string why;
  if (f.kind() == "pde" && f.solver() == "exact" && f.wind_size() > 0)
    FailKey("field.solver", "a v schedule (field.wind) has no exact series; use finite_difference (or auto)");
  if (f.kind() == "pde" && f.solver() == "exact" && !ExactOptions(s).Applies(&why))
    FailKey("field.solver", "the exact series does not solve this truth: " + why + "; use finite_difference (or auto)");
  if (FiniteDifferenceTruth(s)) {
    ValidatePdeSubsteps(s);
    ValidatePdeCost(s);
    ValidatePdeAdvection(s);
  }
  if (f.kind() == "pde" || f.kind() == "puff") ValidateReleasesAndSources(s);
}

}  // namespace coplan
