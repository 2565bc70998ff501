#include "coplan/mission.hpp"

#include <stdexcept>

#include "coplan/invalid.hpp"

namespace coplan {

bool LoopOptions::IsValid(std::string* error) const {
  std::string why;
  if (!MissionLayout::IsValid(&why)) return Invalid(error, why);
  if (!kf.IsValid(&why)) return Invalid(error, "fusion: " + why);
  if (!rls.IsValid(terms.size(), &why)) return Invalid(error, "rls: " + why);
  if (!observer.IsValid(&why)) return Invalid(error, "observer: " + why);
  if (!planner.IsValid(&why)) return Invalid(error, "planner: " + why);
  if (planner.law == MotionLaw::kInfo && estimator != EstimatorKind::kEnsemble)
    return Invalid(error, "planner law info needs the ensemble estimator (its uncertainty picks the path)");
  if (estimator == EstimatorKind::kEnsemble && !ensemble.IsValid(&why)) return Invalid(error, "ensemble: " + why);
  if (estimator == EstimatorKind::kSource && !source.IsValid(&why)) return Invalid(error, "source: " + why);
  return true;
}

const LoopOptions& RequireValid(const LoopOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("mission options: " + why);
  return o;
}

MapperStageOptions MapperStageFor(const LoopOptions& o) {
  return MapperStageFor(o.observer, o.terms, o.estimator, o.ensemble, o.source, o.planner.law == MotionLaw::kInfo,
                        o.planner.info_reach_m);
}

}  // namespace coplan
