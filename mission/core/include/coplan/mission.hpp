// The whole mission in one process: the layout every process shares (mission_layout.hpp) and the
// options of every role's core, as the in-process loop (coplan-sim) and the launcher's check of
// a scenario need them; one row of the trace every run writes.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coplan/cooperative_kf.hpp"
#include "coplan/ensemble.hpp"
#include "coplan/mapper_stage.hpp"
#include "coplan/mission_layout.hpp"
#include "coplan/observer.hpp"
#include "coplan/planner.hpp"
#include "coplan/rls.hpp"
#include "coplan/sensor.hpp"
#include "coplan/source_model.hpp"

namespace coplan {

struct LoopOptions : MissionLayout {
  SensorOptions sensor;
  CooperativeKfOptions kf;
  RlsOptions rls;
  ObserverOptions observer;
  PlannerOptions planner;
  EnsembleOptions ensemble;  // estimator = kEnsemble
  SourceOptions source;      // estimator = kSource
  bool IsValid(std::string* error) const;
};

// o itself when valid; else throws std::invalid_argument with LoopOptions::IsValid's reason.
const LoopOptions& RequireValid(const LoopOptions& o);

// The mapper stage's options of a mission.
MapperStageOptions MapperStageFor(const LoopOptions& o);

}  // namespace coplan
