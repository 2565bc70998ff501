// Run outputs shared by coplan-sim and coplan-mapper: DIR/trace.csv and DIR/summary.json.
#pragma once
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "coplan/mapper_stage.hpp"
#include "coplan/mission_layout.hpp"

namespace coplan {

class TraceWriter {
 public:
  // Opens DIR/trace.csv (creating DIR) and writes the header; throws std::runtime_error.
  TraceWriter(const std::string& dir, const std::vector<std::string>& term_names);
  void Write(const TraceRow& r);
  void Flush() { out_.flush(); }

 private:
  std::ofstream out_;
};

struct RunSummary {
  int steps = 0;
  std::vector<std::string> terms;
  std::vector<double> theta_estimate;  // final theta-hat (formations combined)
  std::vector<double> theta_truth;     // NaN = unknown (written as null)
  // Standard deviation of each theta-hat from the identifier's covariance robust to correlated
  // rows (Rls::robust_covariance); NaN = unknown (written as null).
  std::vector<double> theta_std;
  // Each term's plausible range under the estimator's prior (PriorPlausibleRange; empty: none
  // stated): a final estimate outside it is said (theta_outside_prior, stderr).
  std::vector<std::pair<double, double>> theta_plausible;
  // NaN (written as null) until a step is scored: a run stopped before its first step has no
  // map error, not a perfect one.
  double rmse_initial = std::numeric_limits<double>::quiet_NaN(), rmse_final = std::numeric_limits<double>::quiet_NaN(),
         rmse_final_rel = std::numeric_limits<double>::quiet_NaN();
  double rmse_rel_mean = std::numeric_limits<double>::quiet_NaN();  // time-averaged relative RMSE
  // Steps (of formation 0's rows) whose truth had no excess to score against: left out of
  // final_rel and mean_rel, which are those of the other steps (none: no relative score).
  int steps_empty_truth = 0;
  // The estimator's verdict on its own consistency, for an estimator that checks it (the
  // ensemble): written as estimator_consistent and, when false, estimator_inconsistency (why).
  bool checks_consistency = false, consistent = true;
  std::string inconsistency;
  // The ensemble's identifier's verdict (written as identified when set): puff, leak or none.
  std::string identified;
  double wall_s = 0;
  std::string scenario;
  std::string estimator = "paper";       // estimator.kind whose map and theta these are
  std::string score_mask = "all";        // score.mask the RMSE figures were computed over
  std::string truth_kind, truth_solver;  // field.kind, and a pde's solver as run (exact or finite_difference)
  std::vector<std::pair<std::string, double>> extra;  // further numeric figures (counters)
};

// Writes summary.json with its sanity verdict: "sane" and, when false, "sanity_flags" (also on
// stderr as warnings): SanityFlags below.
void WriteSummary(const std::string& dir, const RunSummary& s);
// What in a summary no run can honestly mean: a theta-hat that is no number or beyond
// kMaxPlausibleTheta (no physical field: 1e3 m2/s, m/s or 1/s), a relative map score below 0 or
// beyond kMaxSaneRelativeRmse (a map a hundred times worse than an empty one), an absolute score
// below 0, a counter or figure that is no number. Unknowns written as null (a truth not known, a
// std not computed) are no flag. One line each, naming the key.
constexpr double kMaxPlausibleTheta = 1e3;
constexpr double kMaxSaneRelativeRmse = 100;
std::vector<std::string> SanityFlags(const RunSummary& s);
// The terms whose final estimate lies outside its prior's plausible range, one line each naming
// the key and the range (not a sanity flag: the estimate may be right and the prior wrong).
std::vector<std::string> OutsidePrior(const RunSummary& s);
// The ensemble estimator's counters as summary figures (ensemble_*).
void AppendEnsembleStatus(const EnsembleEstimator::Status& st, RunSummary* s);
void AppendSourceStatus(const SourceEstimator::Status& st, RunSummary* s);
// The status of the estimator the stage runs (ensemble or source; nothing for the paper's), and
// on stderr the source model's fit warning when the readings did not fit one release.
void AppendEstimatorStatus(const MapperStage& m, RunSummary* s);
// Why the run's map score is no number (a NaN or Inf in the map or the truth, or no map node
// scored), or "" when it is one: such a run fails after writing its outputs.
std::string ScoreFailure(const RunSummary& s);
// The map at held-out sensors (holdout_*), when the truth held any out.
void AppendHoldout(const HoldoutTally& h, RunSummary* s);
// Sets theta_estimate and theta_std from a fused theta-hat and its covariance.
void SetTheta(const ThetaVec& theta, const ThetaMat& cov, RunSummary* s);
// One line per term whose estimate is within kUnidentifiedSigmas standard deviations of zero
// (this run did not tell it from zero), e.g.
//   "theta z_x = 0.00212 +- 0.0034 (std): not told from zero by this run"
constexpr double kUnidentifiedSigmas = 2.0;
std::vector<std::string> UnidentifiedTerms(const RunSummary& s);

// Formats a double so that it reads back to the same value (17 significant digits).
std::string ExactNumber(double v);

}  // namespace coplan
