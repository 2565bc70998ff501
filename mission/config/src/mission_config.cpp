#include "coplan/mission_config.hpp"

#include "coplan/agent_config.hpp"
#include "coplan/fusion_config.hpp"
#include "coplan/mapper_config.hpp"
#include "coplan/planner_config.hpp"

namespace coplan {

void ValidateScenario(const config::Scenario& s) {
  ValidateLayoutKeys(s);
  // Every role's keys, each role's once, as ToLoopOptions maps them (agent, fusion, mapper,
  // planner); then, as a backstop, whatever the loop's own check refuses.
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
  const FusionOptions fusion = FusionOptionsFor(s);
  o.kf = fusion.kf;
  o.rls = fusion.rls;
  const MapperOptions mapper = MapperOptionsFor(s);
  o.observer = mapper.observer;
  o.planner = PlannerOptionsFor(s);
  o.ensemble = mapper.ensemble;
  o.source = mapper.source;
  return o;
}

}  // namespace coplan
