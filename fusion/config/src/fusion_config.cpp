#include "coplan/fusion_config.hpp"

#include <algorithm>

#include "coplan/layout_config.hpp"
#include "coplan/scenario.hpp"
#include "coplan/scenario_defaults.hpp"

namespace coplan {

namespace {

CooperativeKfOptions MapKf(const config::Scenario& s) {
  const auto& fu = s.fusion();
  CooperativeKfOptions kf;
  kf.ts_s = s.time().ts_s();
  // The filter's reading noise: the sensor's, floored so a noise-free run stays well posed.
  kf.sensor_noise_std = std::max(s.sensor().noise_std(), 1.0);
  kf.q_z = fu.q_z();
  kf.q_grad = fu.q_grad();
  kf.q_grad_rel = fu.q_grad_rel();
  kf.q_hess = fu.q_hess();
  kf.q_hess_rel = fu.q_hess_rel();
  kf.q_zt = fu.q_zt();
  kf.q_zt_rel = fu.q_zt_rel();
  kf.q_gt = fu.q_gt();
  kf.gate_sigma = fu.gate_sigma();
  kf.smoother_lag = fu.smoother_lag();
  kf.shape_q_m = fu.shape_q_m();
  kf.init_std_z = fu.init_std_z();
  kf.init_std_grad = fu.init_std_grad();
  kf.init_std_hess = fu.init_std_hess();
  return kf;
}

RlsOptions MapRls(const config::Scenario& s) {
  const auto& r = s.rls();
  RlsOptions o;
  o.forgetting = r.forgetting();
  o.bias_compensation = r.bias_compensation();
  o.compensation = r.compensation();
  o.weighted = r.weighted();
  o.trapezoid = r.trapezoid();
  o.warmup_steps = r.warmup_steps();
  o.stationary_rows_only = StationaryRowsOnly(s);
  o.robust_lag_rows = r.robust_lag_rows();
  o.stationary_tolerance_m = r.stationary_tolerance_m();
  o.prior_mean.assign(s.model().prior_mean().begin(), s.model().prior_mean().end());
  o.prior_std.assign(s.model().prior_std().begin(), s.model().prior_std().end());
  return o;
}

}  // namespace

void ValidateFusionKeys(const config::Scenario& s) {
  const size_t terms = TermList(s).size();
  if (s.model().prior_mean_size() && static_cast<size_t>(s.model().prior_mean_size()) != terms)
    FailKey("model.prior_mean", "needs one value per term");
  if (s.model().prior_std_size() && static_cast<size_t>(s.model().prior_std_size()) != terms)
    FailKey("model.prior_std", "needs one value per term");
  if (StationaryRowsOnly(s) && !PlannerDwell(s))
    FailKey("rls.stationary_rows_only", "needs planner.dwell=true (without held steps the identifier gets no rows)");
  std::string why;
  // The filter's observability: offsets that leave z and lap z apart (cooperative_kf.hpp).
  const MissionLayout lo = ToMissionLayout(s);
  for (size_t i = 0; i < lo.formations.size(); ++i)
    if (!ValidateFormation(lo.formations[i].offsets, &why))
      FailKey("formations[" + std::to_string(i) + "].offsets", why);
  const CooperativeKfOptions kf = MapKf(s);
  if (!kf.IsValid(&why)) FailKey(kf.sensor_noise_std > 0 ? "fusion" : "sensor.noise_std", why);
  if (!MapRls(s).IsValid(terms, &why)) FailKey("rls", why);
}

FusionOptions FusionOptionsFor(const config::Scenario& s) {
  ValidateFusionKeys(s);
  return {MapKf(s), MapRls(s)};
}

CooperativeKfOptions KfOptionsFor(const config::Scenario& s) { return FusionOptionsFor(s).kf; }

RlsOptions RlsOptionsFor(const config::Scenario& s) { return FusionOptionsFor(s).rls; }

}  // namespace coplan
