#include "coplan/agent_config.hpp"

#include <utility>

#include "coplan/scenario.hpp"

namespace coplan {

void ValidateAgentKeys(const config::Scenario& s) {
  const auto& ag = s.agent();
  if (ag.sensor() == "k30" && ag.k30().device().empty())
    FailKey("agent.k30.device", "the K30 sensor needs its serial device (e.g. /dev/ttyUSB0)");
  if (ag.motion() == "topic" && ag.pose() != "topic")
    FailKey("agent.motion", "topic needs agent.pose = topic (an agent that drives a robot must hear where it went)");
  for (const auto& [key, v] : {std::pair<const char*, std::string>{"agent.sensor", ag.sensor()},
                               {"agent.pose", ag.pose()},
                               {"agent.motion", ag.motion()}})
    if (v == "topic" && s.runtime().mode() != "realtime")
      FailKey(key, "topic needs runtime.mode = realtime (a robot runs on the wall clock; lockstep has none)");
  // A sensor whose noise reaches its saturation reads its clip level for much of the time.
  if (!(s.sensor().noise_std() < s.sensor().saturation()))
    FailKey("sensor.noise_std", std::to_string(s.sensor().noise_std()) + " is not below sensor.saturation " +
                                    std::to_string(s.sensor().saturation()));
}

SensorOptions SensorOptionsFor(const config::Scenario& s) {
  ValidateAgentKeys(s);
  SensorOptions o;
  o.noise_std = s.sensor().noise_std();
  o.saturation = s.sensor().saturation();
  return o;
}

}  // namespace coplan
