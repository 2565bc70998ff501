// Scenario loading (JSON validated against the Protobuf schema), --set overrides, range
// validation with the key's path, and conversion into the pure cores' options.
#pragma once
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "coplan/field_source.hpp"
#include "coplan/gridded_field.hpp"
#include "coplan/mission.hpp"
#include "coplan/process.hpp"
#include "coplan/sensor_grid_field.hpp"

#include "scenario.pb.h"

namespace coplan {

// Reads and parses a JSON scenario (throws ConfigError naming the file and the key).
config::Scenario LoadScenarioFile(const std::string& path);
config::Scenario ParseScenarioJson(const std::string& json, const std::string& origin);
// Applies "dotted.key=value" (repeated fields: "formations.0.center_x_m=1", lists "model.terms=lap,z_x").
void ApplyOverride(config::Scenario* s, const std::string& assignment);
// Range and consistency checks; throws ConfigError("key: reason").
void ValidateScenario(const config::Scenario& s);
// Bounds of the keys that size a run (memory and time), checked by ValidateScenario.
constexpr double kMaxDomainM = 10000;       // domain.lx_m, ly_m
constexpr double kMaxTsS = 3600;            // time.ts_s
constexpr int kMaxSteps = 1000000;          // time.steps
constexpr int kMaxGridNodes = 1024;         // field.nx/ny, observer.nx/ny
constexpr int kMaxSubsteps = 100000;        // observer.substeps
constexpr int kMaxScenarioFormations = 64;  // formations (one Waypoint partition each, qos.hpp)

// Load + overrides + validation in one call (what every program does at start-up).
config::Scenario LoadScenario(const std::string& path, const std::vector<std::string>& overrides);

// Conversions into the cores (the scenario must be valid).
LoopOptions ToLoopOptions(const config::Scenario& s);
std::unique_ptr<FieldSource> MakeFieldSource(const config::Scenario& s);
// The simulated truth's options (field.kind = pde).
PdeFieldOptions PdeOptions(const config::Scenario& s);
// Known truth of theta per term (NaN where not known) for simulated fields.
std::vector<double> TruthTheta(const config::Scenario& s);
// planner.law with "auto" resolved (info with the ensemble estimator, ascend else).
std::string PlannerLaw(const config::Scenario& s);
// score.mask with its default resolved: "hull" for sensor_grid fields, "all" otherwise.
std::string ScoreMask(const config::Scenario& s);
std::vector<std::string> TermList(const config::Scenario& s);
std::vector<Eigen::Vector2d> FormationOffsets(const config::Formation& f);

}  // namespace coplan
