// The mapper role's options from a scenario (observer.*, estimator.*, planner.law and
// info_reach_m for the info law's targets): the global observer, the ensemble and the release
// model, as coplan-mapper and coplan-sim run them.
#pragma once
#include "coplan/ensemble.hpp"
#include "coplan/mapper_stage.hpp"
#include "coplan/observer.hpp"
#include "coplan/source_model.hpp"

#include "scenario.pb.h"

namespace coplan {

// The role's options, its keys checked once (throws ConfigError naming the key, ValidateMapperKeys).
struct MapperOptions {
  ObserverOptions observer;
  EnsembleOptions ensemble;
  SourceOptions source;
  MapperStageOptions stage;
};
MapperOptions MapperOptionsFor(const config::Scenario& s);
// Each of them alone (the same check).
ObserverOptions ObserverOptionsFor(const config::Scenario& s);
EnsembleOptions EnsembleOptionsFor(const config::Scenario& s);
SourceOptions SourceOptionsFor(const config::Scenario& s);
MapperStageOptions MapperStageOptionsFor(const config::Scenario& s);
void ValidateMapperKeys(const config::Scenario& s);

}  // namespace coplan
