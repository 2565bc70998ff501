// The scenario's truth field (field.*): its options and the field source a run samples.
#pragma once
#include <memory>
#include <string>

#include "coplan/exact_field.hpp"
#include "coplan/field_source.hpp"

#include "scenario.pb.h"

namespace coplan {

// The simulated truth's options (field.kind = pde).
PdeFieldOptions PdeOptions(const config::Scenario& s);
// The same truth's options for the exact series.
ExactFieldOptions ExactOptions(const config::Scenario& s);
// Whether a pde truth is solved by finite differences (field.solver, and with `auto` whether the
// exact series applies): what a shared truth file holds. False for every other kind.
bool FiniteDifferenceTruth(const config::Scenario& s);
// The truth as run, in words: "pde, exact series (26 x 26 sine modes)", "pde, finite differences
// on 141 x 141 nodes (29 sub-steps per step)", or the kind.
std::string DescribeTruth(const config::Scenario& s);
// The largest |reading| a simulated sensor (agent.sensor = sim) of this scenario's simulated truth
// (pde, puff) can give, noise aside: its ambient, its release's peak and every source's rate times
// its time on within the run (the maximum principle: with D >= 0, decay >= 0 and the walls at
// ambient nothing else raises the field). 0 when unknown (a recording, a real sensor).
double SimulatedReadingBound(const config::Scenario& s);
// The truth of field.kind (a recording, a NetCDF grid, an analytic puff or the simulated PDE).
std::unique_ptr<FieldSource> MakeFieldSource(const config::Scenario& s);
// The field.* keys' consistency (kind and its inputs, the score mask, the simulated truth's
// explicit sub-steps); throws ConfigError naming the key.
void ValidateField(const config::Scenario& s);

}  // namespace coplan
