#include "coplan/agent_config.hpp"

#include <utility>

#include "coplan/ros2_std.hpp"
#include "coplan/scenario.hpp"

namespace coplan {

void ValidateAgentKeys(const config::Scenario& s) {
  const auto& ag = s.agent();
  if (ag.sensor() == "k30" && ag.k30().device().empty())
    FailKey("agent.k30.device", "the K30 sensor needs its serial device (e.g. /dev/ttyUSB0)");
  if (ag.motion() == "topic" && ag.pose() != "topic")
    FailKey("agent.motion", "topic needs agent.pose = topic (an agent that drives a robot must hear where it went)");
  if (ag.motion() == "ros2_twist" && ag.pose() != "ros2_odometry")
    FailKey("agent.motion",
            "ros2_twist needs agent.pose = ros2_odometry (the tracking controller steers by the robot's odometry)");
  for (const auto& [key, v] : {std::pair<const char*, std::string>{"agent.sensor", ag.sensor()},
                               {"agent.pose", ag.pose()},
                               {"agent.motion", ag.motion()}})
    if ((v == "topic" || v.rfind("ros2_", 0) == 0) && s.runtime().mode() != "realtime")
      FailKey(key, v + " needs runtime.mode = realtime (a robot runs on the wall clock; lockstep has none)");
  const auto& r = ag.ros2();
  std::string ns = r.namespace_();
  for (size_t at; (at = ns.find("{id}")) != std::string::npos;) ns.replace(at, 4, "0");
  if (!ns.empty() && !wire::Ros2NameProblem(ns).empty())
    FailKey("agent.ros2.namespace", "'" + r.namespace_() + "': " + wire::Ros2NameProblem(ns));
  for (const auto& [key, v] : {std::pair<const char*, std::string>{"agent.ros2.odom_topic", r.odom_topic()},
                               {"agent.ros2.cmd_vel_topic", r.cmd_vel_topic()},
                               {"agent.ros2.gas_topic", r.gas_topic()}})
    if (!wire::Ros2NameProblem(v).empty()) FailKey(key, "'" + v + "': " + wire::Ros2NameProblem(v));
  if (ag.sensor() == "ros2_gas" && wire::GasUnitsOf(s.output().units()) == wire::kGasUnitsNotValid)
    FailKey("output.units",
            "'" + s.output().units() +
                "' has no olfaction_msgs/GasSensor units constant (agent.sensor = ros2_gas; known: ppm, "
                "ppb, V, A, ohm, ppm*m, degC, %RH)");
  // A sensor whose noise reaches its saturation reads its clip level for much of the time.
  if (!(s.sensor().noise_std() < s.sensor().saturation()))
    FailKey("sensor.noise_std", std::to_string(s.sensor().noise_std()) + " is not below sensor.saturation " +
                                    std::to_string(s.sensor().saturation()));
}

Ros2RobotTopics Ros2TopicsOf(const config::Agent& ag, int id) {
  std::string ns = ag.ros2().namespace_();
  for (size_t at; (at = ns.find("{id}")) != std::string::npos;) ns.replace(at, 4, std::to_string(id));
  return {wire::Ros2Topic(ns, ag.ros2().odom_topic()), wire::Ros2Topic(ns, ag.ros2().cmd_vel_topic()),
          wire::Ros2Topic(ns, ag.ros2().gas_topic())};
}

SensorOptions SensorOptionsFor(const config::Scenario& s) {
  ValidateAgentKeys(s);
  SensorOptions o;
  o.noise_std = s.sensor().noise_std();
  o.saturation = s.sensor().saturation();
  return o;
}

}  // namespace coplan
