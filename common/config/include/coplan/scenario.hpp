// Scenario files, generically: JSON checked strictly and against the Protobuf schema, --set
// overrides, and the schema's own admissible values ((range) on numbers, (choices) on strings).
// No role's rules: those are in each role's config folder, and the whole mission's in
// mission_config.hpp (LoadScenario).
#pragma once
#include <string>
#include <vector>

#include "coplan/process.hpp"

#include "scenario.pb.h"

namespace coplan {

// A value as a message quotes it: at most kQuotedValueChars of it, then "..." (a 10 MB cell of a
// recording is not echoed whole).
constexpr size_t kQuotedValueChars = 80;
std::string QuoteValue(const std::string& v);

// Throws ConfigError("key: why").
[[noreturn]] void FailKey(const std::string& key, const std::string& why);

// Reads and parses a JSON scenario (throws ConfigError naming the file and the key).
config::Scenario LoadScenarioFile(const std::string& path);
config::Scenario ParseScenarioJson(const std::string& json, const std::string& origin);
// Applies "dotted.key=value" (repeated fields: "formations.0.center_x_m=1", lists "model.terms=lap,z_x").
void ApplyOverride(config::Scenario* s, const std::string& assignment);
// The schema's checks: every floating-point key finite, every number that has a (range) in it,
// every string that has (choices) one of them (set or defaulted); throws ConfigError naming the key.
void CheckSchema(const config::Scenario& s);
// The file, the overrides, data paths made relative to the scenario's folder, and CheckSchema.
config::Scenario LoadScenarioChecked(const std::string& path, const std::vector<std::string>& overrides);

// Files a run reads are read only when they are regular files below a size limit, named in the
// message (a device such as /dev/zero, a FIFO, a directory or a huge file is refused at once):
// throws ConfigError("PATH: ...") naming `what` (the key or option that names the file).
void RequireReadableFile(const std::string& path, double max_bytes, const std::string& what);
constexpr double kMaxScenarioBytes = 16.0 * (1 << 20);  // a scenario file: 16 MiB
constexpr double kMaxCsvBytes = 256.0 * (1 << 20);      // a sensor-grid recording or its baseline
constexpr double kMaxNetcdfBytes = 4096.0 * (1 << 20);  // a NetCDF truth (its values are capped apart)

// Bounds of the keys that size a run (memory and time).
constexpr double kMaxDomainM = 10000;       // domain.lx_m, ly_m
constexpr double kMaxTsS = 3600;            // time.ts_s
constexpr int kMaxSteps = 1000000;          // time.steps
constexpr int kMaxGridNodes = 1024;         // field.nx/ny, observer.nx/ny
constexpr int kMaxSubsteps = 100000;        // observer.substeps
constexpr int kMaxScenarioFormations = 64;  // formations (one Waypoint partition each, qos.hpp)
constexpr int kMaxFormationAgents = 64;     // formations[].offsets: agents of one formation (its filter's rows)
constexpr int kMaxMissionAgents = 1024;     // agents of a mission (one process each: coplan-launch plans them all)
// The cost check: the most explicit grid-node updates a step may take in the simulated truth, and
// in the ensemble (members x nodes x sub-steps), each. About 1.7 ns an update on this project's
// 2-core reference machine (the 141 x 141 finite-difference truth of default.json: 5.8e5 updates
// a step, 1 ms): 1e9 is about 2 s a step, a 575-step mission in 20 minutes. A scenario beyond it
// (field.nx = ny = 1024 with D = 0.05: 1.7e10, 12 s a step) is refused naming the keys.
constexpr double kMaxNodeUpdatesPerStep = 1e9;

}  // namespace coplan
