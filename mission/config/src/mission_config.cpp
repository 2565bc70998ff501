#include "coplan/mission_config.hpp"

#include "coplan/agent_config.hpp"
#include "coplan/fusion_config.hpp"
#include "coplan/mapper_config.hpp"
#include "coplan/planner_config.hpp"

namespace coplan {

void ValidateScenario(const config::Scenario& s) {
  ValidateLayoutKeys(s);
  ValidateAgentKeys(s);
  ValidateFusionKeys(s);
  ValidateMapperKeys(s);
  ValidatePlannerKeys(s);
  // Backstop: whatever the loop's own check refuses is refused here, before any program starts.
  std::string why;
  if (!ToLoopOptions(s).IsValid(&why)) FailKey("scenario", why);
}

config::Scenario LoadScenario(const std::string& path, const std::vector<std::string>& overrides) {
  config::Scenario s = LoadScenarioChecked(path, overrides);
  ValidateScenario(s);
  return s;
}

LoopOptions ToLoopOptions(const config::Scenario& s) {
  LoopOptions o;
  static_cast<MissionLayout&>(o) = ToMissionLayout(s);
  o.sensor = SensorOptionsFor(s);
  o.kf = KfOptionsFor(s);
  o.rls = RlsOptionsFor(s);
  o.observer = ObserverOptionsFor(s);
  o.planner = PlannerOptionsFor(s);
  o.ensemble = EnsembleOptionsFor(s);
  o.source = SourceOptionsFor(s);
  return o;
}

}  // namespace coplan
