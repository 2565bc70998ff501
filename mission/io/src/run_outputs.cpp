#include "coplan/run_outputs.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <iostream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "coplan/scenario_defaults.hpp"

namespace coplan {

std::string ExactNumber(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

namespace {
// A number as summary.json holds it: NaN and the infinities (not JSON numbers) as null.
nlohmann::ordered_json JsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json();
}
}  // namespace

TraceWriter::TraceWriter(const std::string& dir, const std::vector<std::string>& terms) {
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/trace.csv";
  out_.open(path);
  if (!out_) throw std::runtime_error("cannot write " + path);
  out_ << "step,t_s,formation,center_x_m,center_y_m,z_hat,z_bar,error,rmse,rmse_rel";
  for (const auto& t : terms) out_ << ",theta_" << t;
  out_ << "\n";
}

void TraceWriter::Write(const TraceRow& r) {
  out_ << r.step << ',' << ExactNumber(r.t_s) << ',' << r.formation << ',' << ExactNumber(r.center.x()) << ','
       << ExactNumber(r.center.y()) << ',' << ExactNumber(r.z_hat) << ',' << ExactNumber(r.z_bar) << ','
       << ExactNumber(r.error) << ',' << ExactNumber(r.rmse) << ',' << ExactNumber(r.rmse_rel);
  for (double t : r.theta) out_ << ',' << ExactNumber(t);
  // Row by row to the file: a run killed mid-way leaves a trace of every step it finished.
  out_ << '\n' << std::flush;
}

namespace {

double D(long long n) { return static_cast<double>(n); }

// prefix + name for each counter, in order.
void AppendCounters(const std::string& prefix, std::initializer_list<std::pair<const char*, double>> counters,
                    RunSummary* s) {
  for (const auto& [name, value] : counters) s->extra.emplace_back(prefix + name, value);
}

}  // namespace

// Each estimator's counters, a row of the summary per field (their names are the fields').
// clang-format off
void AppendEnsembleStatus(const EnsembleEstimator::Status& st, RunSummary* s) {
  AppendCounters("ensemble_", {{"assimilated", D(st.assimilated)}, {"rejected_gate", D(st.rejected_gate)},
                               {"readmitted", D(st.readmitted)}, {"gate_distrust_events", D(st.distrust_events)},
                               {"downweighted", D(st.downweighted)}, {"rejected_outside", D(st.rejected_outside)},
                               {"rejected_nonfinite", D(st.rejected_nonfinite)}, {"reset_members", D(st.reset_members)},
                               {"divergence_events", D(st.divergence_events)},
                               {"collapsed_steps", D(st.collapsed_steps)}, {"nis_mean", st.nis_mean}}, s);
}

void AppendSourceStatus(const SourceEstimator::Status& st, RunSummary* s) {
  AppendCounters("source_", {{"assimilated", D(st.assimilated)}, {"rejected_outside", D(st.rejected_outside)},
                             {"rejected_nonfinite", D(st.rejected_nonfinite)}, {"fits", D(st.fits)},
                             {"restarts", D(st.restarts)}, {"restarts_kept", D(st.restarts_kept)},
                             {"misfit_steps", D(st.misfit_steps)}}, s);
  if (st.fits > 0) AppendCounters("source_", {{"chi2_per_reading", st.chi2_per_reading}}, s);  // none before a fit
}
// clang-format on

// The identifier's verdict, each fit's chi^2 and the leak fit's source with its std.
void AppendIdentifier(const ReleaseIdentifier& id, RunSummary* s) {
  using M = ReleaseIdentifier::Model;
  s->identified = id.model() == M::kPuff            ? "puff"
                  : id.model() == M::kLeak          ? "leak"
                  : id.model() == M::kSwitchingLeak ? "switching_leak"
                                                    : "none";
  for (const auto& [name, f] : {std::pair<std::string, const SourceEstimator*>{"puff_", &id.puff()},
                                {"leak_", &id.leak()},
                                {"switching_leak_", &id.switching()}})
    if (f->status().fitted) {
      AppendCounters(name, {{"chi2_per_reading", f->status().chi2_per_reading}}, s);
      if (std::isfinite(f->status().predictive_chi2))  // none until a reading came after its first fit
        AppendCounters(name, {{"predictive_chi2", f->status().predictive_chi2}}, s);
    }
  // The leak the readings show (the switching one's, with its pause), else the plain leak's fit.
  const SourceEstimator& f = id.leaky() ? *id.leaky() : id.leak();
  if (!f.status().fitted) return;
  if (id.model() == M::kSwitchingLeak) {
    const Eigen::VectorXd sd = f.release_std();
    AppendCounters(
        "leak_",
        {{"stop_s", f.leak_stop()}, {"stop_std", sd(5)}, {"restart_s", f.leak_restart()}, {"restart_std", sd(6)}}, s);
  }
  const Eigen::Vector4d r = f.release();
  const Eigen::VectorXd sd = f.release_std();
  AppendCounters("leak_",
                 {{"x_m", r(1)},
                  {"x_std", sd(1)},
                  {"y_m", r(2)},
                  {"y_std", sd(2)},
                  {"rate_per_s", r(0)},
                  {"rate_std", sd(0)},
                  {"sigma_m", r(3)},
                  {"sigma_std", sd(3)},
                  {"start_s", f.leak_start()},
                  {"start_std", sd(4)}},
                 s);
}

void AppendEstimatorStatus(const MapperStage& m, RunSummary* s) {
  if (const EnsembleEstimator* en = m.ensemble()) {
    AppendEnsembleStatus(en->status(), s);
    s->checks_consistency = true;
    s->inconsistency = en->ConsistencyProblem();
    s->consistent = s->inconsistency.empty();
    if (!s->consistent)
      std::cerr << "warning: the ensemble's estimate is not consistent with its readings: " << s->inconsistency
                << "; theta, its std and the map are not to be trusted (summary.json estimator_consistent)\n";
    if (const ReleaseIdentifier* id = en->identifier()) AppendIdentifier(*id, s);
    const EnsembleEstimator::Peak pk = en->MembersPeak();
    AppendCounters("ensemble_peak_", {{"x_m", pk.x_m}, {"x_std", pk.x_std}, {"y_m", pk.y_m}, {"y_std", pk.y_std}}, s);
    if (en->has_release()) {
      const EnsembleEstimator::Release r = en->release();
      AppendCounters("ensemble_release_",
                     {{"rate", r.rate},
                      {"rate_std", r.rate_std},
                      {"x_m", r.x_m},
                      {"x_std", r.x_std},
                      {"y_m", r.y_m},
                      {"y_std", r.y_std}},
                     s);
    }
  }
  if (const SourceEstimator* so = m.source()) {
    AppendSourceStatus(so->status(), s);
    const std::string w = so->FitWarning();
    if (!w.empty()) std::cerr << "warning: " << w << "\n";
  }
}

std::string ScoreFailure(const RunSummary& s) {
  if (std::isfinite(s.rmse_final_rel) && std::isfinite(s.rmse_rel_mean)) return "";
  if (s.steps > 0 && s.steps_empty_truth >= s.steps && std::isfinite(s.rmse_final))
    return "";  // nothing to score against
  return "the map's score is not a number (final relative RMSE " + std::to_string(s.rmse_final_rel) +
         "): a NaN or Inf in the map or the truth, or no map node inside score.mask = " + s.score_mask;
}

void AppendHoldout(const HoldoutTally& h, RunSummary* s) {
  if (h.sensors == 0) return;
  s->extra.insert(s->extra.end(), {{"holdout_sensors", static_cast<double>(h.sensors)},
                                   {"holdout_rmse_map", h.Rmse(h.se_map)},
                                   {"holdout_rmse_spline", h.Rmse(h.se_spline)},
                                   {"holdout_rmse_empty", h.Rmse(h.se_empty)}});
}

namespace {
// A D-hat below 0 by more than 3 of its reported std (or with no std): outside the model's range
// (D >= 0). One within its noise of 0 (a truth with D = 0 gives them) is an estimate, not nonsense.
bool NegativeBeyondItsStd(double est, double std) { return est < 0 && !(std::isfinite(std) && -est <= 3 * std); }
}  // namespace

std::vector<std::string> SanityFlags(const RunSummary& s) {
  std::vector<std::string> flags;
  auto text = [](double v) { return ExactNumber(v); };
  for (size_t i = 0; i < s.terms.size(); ++i) {
    const double est = i < s.theta_estimate.size() ? s.theta_estimate[i] : NAN;
    const std::string key = "theta." + s.terms[i] + ".estimate";
    if (!std::isfinite(est)) flags.push_back(key + ": no number (the identifier gave none)");
    else if (std::abs(est) > kMaxPlausibleTheta)
      flags.push_back(key + " " + text(est) + ": beyond +-1e3, no physical field");
    else if (s.terms[i] == "lap" && NegativeBeyondItsStd(est, i < s.theta_std.size() ? s.theta_std[i] : NAN))
      flags.push_back(key + " " + text(est) +
                      ": a negative diffusivity beyond 3 of its std, outside the model's range (D >= 0)");
  }
  for (const auto& [key, v] :
       {std::pair<const char*, double>{"rmse.final_rel", s.rmse_final_rel}, {"rmse.mean_rel", s.rmse_rel_mean}})
    if (std::isfinite(v) && !(v >= 0 && v <= kMaxSaneRelativeRmse))
      flags.push_back(std::string(key) + " " + text(v) + ": beyond the sanity range [0, 100]");
  for (const auto& [key, v] :
       {std::pair<const char*, double>{"rmse.initial", s.rmse_initial}, {"rmse.final", s.rmse_final}})
    if (std::isfinite(v) && v < 0) flags.push_back(std::string(key) + " " + text(v) + ": below 0");
  for (const auto& [key, v] : s.extra)
    if (!std::isfinite(v)) flags.push_back(key + ": no number");
  return flags;
}

std::vector<std::string> OutsidePrior(const RunSummary& s) {
  std::vector<std::string> lines;
  for (size_t i = 0; i < s.terms.size() && i < s.theta_plausible.size() && i < s.theta_estimate.size(); ++i) {
    const double est = s.theta_estimate[i];
    const auto [lo, hi] = s.theta_plausible[i];
    if (std::isfinite(est) && (est < lo || est > hi))
      lines.push_back("theta." + s.terms[i] + ".estimate " + ExactNumber(est) +
                      ": outside its prior's plausible range [" + ExactNumber(lo) + ", " + ExactNumber(hi) + "] (" +
                      ExactNumber(kPlausibleSigmas) + " prior sigmas): the prior or the estimate is wrong");
  }
  return lines;
}

void WriteSummary(const std::string& dir, const RunSummary& s) {
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/summary.json";
  std::ofstream o(path);
  if (!o) throw std::runtime_error("cannot write " + path);
  nlohmann::ordered_json j;
  j["scenario"] = s.scenario;
  j["estimator"] = s.estimator;
  j["score_mask"] = s.score_mask;
  if (!s.truth_kind.empty()) {
    j["truth"] = {{"kind", s.truth_kind}};
    if (!s.truth_solver.empty()) j["truth"]["solver"] = s.truth_solver;
  }
  j["steps"] = s.steps;
  j["terms"] = s.terms;
  nlohmann::ordered_json& theta = j["theta"] = nlohmann::ordered_json::object();
  for (size_t i = 0; i < s.terms.size(); ++i) {
    auto at = [&](const std::vector<double>& v) { return JsonNumber(i < v.size() ? v[i] : NAN); };
    theta[s.terms[i]] = {{"estimate", at(s.theta_estimate)}, {"std", at(s.theta_std)}, {"truth", at(s.theta_truth)}};
    if (i < s.theta_plausible.size() && std::isfinite(s.theta_plausible[i].first) &&
        std::isfinite(s.theta_plausible[i].second))
      theta[s.terms[i]]["prior_range"] = {s.theta_plausible[i].first, s.theta_plausible[i].second};
  }
  const std::vector<std::string> outside = OutsidePrior(s);
  if (!outside.empty()) j["theta_outside_prior"] = outside;
  for (const std::string& line : outside) std::cerr << "warning: " + dir + "/summary.json: " + line + "\n";
  j["rmse"] = {{"initial", JsonNumber(s.rmse_initial)},
               {"final", JsonNumber(s.rmse_final)},
               {"final_rel", JsonNumber(s.rmse_final_rel)},
               {"mean_rel", JsonNumber(s.rmse_rel_mean)}};
  if (s.steps_empty_truth > 0) j["rmse"]["steps_empty_truth"] = s.steps_empty_truth;
  if (s.checks_consistency) {
    j["estimator_consistent"] = s.consistent;
    if (!s.consistent) j["estimator_inconsistency"] = s.inconsistency;
  }
  if (!s.identified.empty()) j["identified"] = s.identified;
  for (const auto& kv : s.extra) j[kv.first] = JsonNumber(kv.second);
  j["wall_s"] = JsonNumber(s.wall_s);
  const std::vector<std::string> flags = SanityFlags(s);
  j["sane"] = flags.empty();
  if (!flags.empty()) j["sanity_flags"] = flags;
  for (const std::string& f : flags) std::cerr << "warning: " + path + ": " + f + "\n";
  // Numbers print as the shortest text that reads back to the same double.
  o << j.dump(2) << "\n";
}

void SetTheta(const ThetaVec& theta, const ThetaMat& cov, RunSummary* s) {
  s->theta_estimate.assign(theta.data(), theta.data() + theta.size());
  s->theta_std.assign(static_cast<size_t>(theta.size()), NAN);
  if (cov.rows() != theta.size() || cov.cols() != theta.size()) return;
  for (Eigen::Index i = 0; i < theta.size(); ++i)
    if (cov(i, i) >= 0) s->theta_std[static_cast<size_t>(i)] = std::sqrt(cov(i, i));
}

std::vector<std::string> UnidentifiedTerms(const RunSummary& s) {
  std::vector<std::string> out;
  for (size_t i = 0; i < s.terms.size() && i < s.theta_estimate.size() && i < s.theta_std.size(); ++i) {
    const double est = s.theta_estimate[i], sd = s.theta_std[i];
    if (!std::isfinite(est) || !std::isfinite(sd) || std::abs(est) > kUnidentifiedSigmas * sd) continue;
    char buf[200];
    std::snprintf(buf, sizeof buf, "theta %s = %.3g +- %.2g (std): not told from zero by this run", s.terms[i].c_str(),
                  est, sd);
    out.push_back(buf);
  }
  return out;
}

}  // namespace coplan
