#include "coplan/mapper_config.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "coplan/layout_config.hpp"
#include "coplan/scenario.hpp"
#include "coplan/scenario_defaults.hpp"

namespace coplan {

namespace {

std::vector<Term> Terms(const config::Scenario& s) { return ToMissionLayout(s).terms; }

ObserverOptions MapObserver(const config::Scenario& s) {
  const auto& ob = s.observer();
  ObserverOptions o;
  o.grid = GridGeometry::Spanning(s.domain().lx_m(), s.domain().ly_m(), ob.nx(), ob.ny());
  o.ts_s = s.time().ts_s();
  o.ambient = s.field().ambient();
  o.substeps = ob.substeps();
  o.safety = ob.safety();
  o.max_diffusivity = ob.max_diffusivity();
  o.kernel_radius_m = ob.kernel_radius_m();
  o.gain = ob.gain();
  o.taylor_injection = ob.injection() == "taylor";
  return o;
}

SourceOptions MapSource(const config::Scenario& s) {
  const auto& so = s.estimator().source();
  SourceOptions src;
  src.domain = GridGeometry::Spanning(s.domain().lx_m(), s.domain().ly_m(), 4, 4);  // the walls
  src.ts_s = s.time().ts_s();
  src.ambient = s.field().ambient();
  src.terms = Terms(s);
  src.modes = so.modes();
  src.d_initial_m2_s = so.d_initial_m2_s();
  src.sigma_initial_m = so.sigma_initial_m();
  src.min_readings = so.min_readings();
  src.starts_per_axis = so.starts_per_axis();
  src.starts_polished = std::min(src.starts_polished, src.starts_per_axis * src.starts_per_axis);
  src.iterations_per_step = so.iterations_per_step();
  src.misfit_chi2 = so.misfit_chi2();
  src.nonnegative = so.nonnegative();
  src.shape = so.shape() == "leak" ? SourceShape::kLeak : SourceShape::kPuff;
  src.max_readings = so.max_readings();
  return src;
}

void MapEnsemblePrior(const config::Ensemble& en, EnsembleOptions* e) {
  e->d_median_m2_s = en.d_median_m2_s();
  e->d_log_std = en.d_log_std();
  e->v_std_m_s = en.v_std_m_s();
  e->decay_std_1_s = en.decay_std_1_s();
  e->d_log_floor = en.d_log_floor();
  e->v_floor_m_s = en.v_floor_m_s();
  e->blobs_max = en.blobs_max();
  e->blob_amplitude_min = en.blob_amplitude_min();
  e->blob_amplitude_max = en.blob_amplitude_max();
  e->blob_sigma_min_m = en.blob_sigma_min_m();
  e->blob_sigma_max_m = en.blob_sigma_max_m();
  e->release_rate_std = en.release_rate_std();
  e->release_rate_walk = en.release_rate_walk();
  e->release_sigma_m = en.release_sigma_m();
  e->release_position_walk_m = en.release_position_walk_m();
  e->v_walk_m_s = en.v_walk_m_s();
  e->field_error_rel = en.field_error_rel();
  e->field_error_length_m = en.field_error_length_m();
  e->field_error_modes = en.field_error_modes();
}

EnsembleOptions MapEnsemble(const config::Scenario& s) {
  const auto& en = s.estimator().ensemble();
  EnsembleOptions e;
  e.grid = GridGeometry::Spanning(s.domain().lx_m(), s.domain().ly_m(), en.nx(), en.ny());
  e.ts_s = s.time().ts_s();
  e.ambient = s.field().ambient();
  e.members = en.members();
  e.seed = s.seed() ^ 0x5EED5EEDull;  // its own stream: the sensors' draws stay those of the paper runs
  e.terms = Terms(s);
  MapEnsemblePrior(en, &e);
  e.max_diffusivity = s.observer().max_diffusivity();
  e.max_substeps = en.max_substeps();
  e.localisation_m = en.localisation_m();
  e.rtps_field = en.rtps_field();
  e.rtps_theta = en.rtps_theta();
  e.gate_sigma = en.gate_sigma();
  e.huber_sigma = en.huber_sigma();
  e.nonnegative = en.nonnegative();
  // The identifier's fits take estimator.source.*'s settings (their domain, ts, ambient and terms
  // are the ensemble's own: EnsembleOptions::Identifier).
  e.identifier.enabled = en.identify();
  e.identifier.source = MapSource(s);
  e.identifier.trust_chi2 = en.identify_trust_chi2();
  e.identifier.leak_modes = en.identify_leak_modes();
  return e;
}

// The ensemble and the release model run the PDE forward: the terms they can run.
void RequireLinearTerms(const config::Scenario& s, const std::string& kind) {
  for (const auto& n : TermList(s))
    if (n != "lap" && n != "z_x" && n != "z_y" && n != "z")
      FailKey("model.terms",
              "term '" + n + "' is not supported by estimator.kind = " + kind + " (supported: lap, z_x, z_y, z)");
}

// The cost check (kMaxNodeUpdatesPerStep): members x nodes x the sub-steps a member at the
// prior's largest D takes (at most max_substeps), the explicit scheme's diffusion limit.
void ValidateEnsembleCost(const EnsembleOptions& e) {
  const double h = std::min(e.grid.dx, e.grid.dy);
  const double substeps =
      std::min<double>(e.max_substeps, std::ceil(e.ts_s * 4 * e.max_diffusivity / (e.safety * h * h)));
  const double updates = static_cast<double>(e.members) * e.grid.size() * std::max(1.0, substeps);
  if (updates <= kMaxNodeUpdatesPerStep) return;
  std::ostringstream m;
  m << std::setprecision(3) << "the ensemble would take up to " << updates << " grid-node updates per step ("
    << e.members << " members x " << e.grid.nx << " x " << e.grid.ny << " nodes x " << substeps
    << " sub-steps at its largest D), more than the budget of " << kMaxNodeUpdatesPerStep
    << " (about 2 s per step): fewer estimator.ensemble.members or a coarser estimator.ensemble.nx/ny";
  FailKey("estimator.ensemble.members, nx, ny", m.str());
}

void ValidateEstimator(const config::Scenario& s) {
  const auto& es = s.estimator();
  std::string why;
  if (es.kind() == "source") {
    RequireLinearTerms(s, "source");
    const auto named = TermList(s);
    if (std::find(named.begin(), named.end(), "lap") == named.end())
      FailKey("model.terms", "estimator.kind = source needs the term lap (a release spreads)");
    if (!MapSource(s).IsValid(&why)) FailKey("estimator.source", why);
  }
  if (es.kind() == "ensemble") {
    const auto& en = es.ensemble();
    if (en.blob_amplitude_max() < en.blob_amplitude_min())
      FailKey("estimator.ensemble.blob_amplitude_max", "must be >= blob_amplitude_min");
    if (en.blob_sigma_max_m() < en.blob_sigma_min_m())
      FailKey("estimator.ensemble.blob_sigma_max_m", "must be >= blob_sigma_min_m");
    RequireLinearTerms(s, "ensemble");
    const EnsembleOptions e = MapEnsemble(s);
    if (!e.IsValid(&why)) FailKey("estimator.ensemble", why);
    ValidateEnsembleCost(e);
  }
}

}  // namespace

void ValidateMapperKeys(const config::Scenario& s) {
  std::string why;
  const ObserverOptions ob = MapObserver(s);
  if (!ob.IsValid(&why)) FailKey(ob.SubstepsStable() ? "observer" : "observer.substeps", why);
  ValidateEstimator(s);
}

MapperOptions MapperOptionsFor(const config::Scenario& s) {
  ValidateMapperKeys(s);
  MapperOptions o{MapObserver(s), MapEnsemble(s), MapSource(s), {}};
  o.stage = MapperStageFor(o.observer, Terms(s), ToMissionLayout(s).estimator, o.ensemble, o.source,
                           PlannerLaw(s) == "info", s.planner().info_reach_m());
  return o;
}

ObserverOptions ObserverOptionsFor(const config::Scenario& s) { return MapperOptionsFor(s).observer; }

EnsembleOptions EnsembleOptionsFor(const config::Scenario& s) { return MapperOptionsFor(s).ensemble; }

SourceOptions SourceOptionsFor(const config::Scenario& s) { return MapperOptionsFor(s).source; }

MapperStageOptions MapperStageOptionsFor(const config::Scenario& s) { return MapperOptionsFor(s).stage; }

}  // namespace coplan
