// Scenario keys whose default depends on other keys, resolved in one place for every role.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "scenario.pb.h"

namespace coplan {

// planner.law with "auto" resolved (info with the ensemble estimator, ascend else).
std::string PlannerLaw(const config::Scenario& s);
// planner.dwell unless set: true for the paper's pipeline.
bool PlannerDwell(const config::Scenario& s);
// rls.stationary_rows_only unless set: as planner.dwell.
bool StationaryRowsOnly(const config::Scenario& s);
// score.mask with its default resolved: "hull" for sensor_grid fields, "all" otherwise.
std::string ScoreMask(const config::Scenario& s);
// model.terms, "lap" when none is given.
std::vector<std::string> TermList(const config::Scenario& s);
// A formation's slot offsets about its centroid (the default: one agent at the centre, three on
// a triangle of formations[].radius_m).
std::vector<Eigen::Vector2d> FormationOffsets(const config::Formation& f);
// Known truth of theta per term (NaN where not known) for simulated fields.
std::vector<double> TruthTheta(const config::Scenario& s);
// The plausible range of each term's theta under the estimator's prior (estimator.kind): the
// paper's and the source model's identifier model.prior_mean +- kPlausibleSigmas model.prior_std;
// the ensemble's log-normal D median x exp(+-kPlausibleSigmas d_log_std), and 0 +-
// kPlausibleSigmas v_std_m_s (z_x, z_y) or decay_std_1_s (z). {-inf, inf} for a term the prior
// does not bound. A final theta outside it says so (summary.json, stderr): the prior or the
// estimate is wrong.
constexpr double kPlausibleSigmas = 5;
std::vector<std::pair<double, double>> PriorPlausibleRange(const config::Scenario& s);

}  // namespace coplan
