#include "robots.hpp"

#include <algorithm>
#include <iostream>
#include <sstream>

#include "coplan/process.hpp"

#include "processes.hpp"

namespace coplan {

namespace {
// k30-pty: the agent's driver asks this many times a step, so a reading is never older than
// half a step when the step samples it.
constexpr int kK30RequestsPerStep = 2;
constexpr double kMinK30TimeoutS = 0.05;  // agent.k30.timeout_s's lower bound (scenario.proto)
}  // namespace

RobotPlan ParseRobots(const std::string& spec, const std::vector<std::string>& faults, int agents, bool realtime) {
  RobotPlan p;
  if (spec.empty()) {
    if (!faults.empty()) throw InputError("--k30-fault: needs --robots k30-pty");
    return p;
  }
  const size_t colon = spec.find(':');
  p.kind = spec.substr(0, colon);
  if (p.kind != "sim" && p.kind != "sim-ros2" && p.kind != "k30-pty" && p.kind != "external")
    throw InputError("--robots " + spec + ": unknown kind '" + p.kind +
                     "' (known: sim, sim-ros2, k30-pty, external; optionally :IDS)");
  if (!realtime) throw InputError("--robots " + spec + ": needs --mode realtime (a robot runs on the wall clock)");
  if (colon == std::string::npos) {
    for (int i = 0; i < agents; ++i) p.agents.insert(i);
  } else {
    std::stringstream ss(spec.substr(colon + 1));
    std::string id;
    while (std::getline(ss, id, ',')) {
      size_t used = 0;
      int v = -1;
      try {
        v = std::stoi(id, &used);
      } catch (const std::logic_error&) {}
      if (used != id.size() || v < 0 || v >= agents)
        throw InputError("--robots " + spec + ": '" + id + "' is not an agent id (0.." + std::to_string(agents - 1) +
                         ")");
      p.agents.insert(v);
    }
    if (p.agents.empty()) throw InputError("--robots " + spec + ": no agent ids after ':'");
  }
  for (const auto& f : faults) {
    const size_t c = f.find(':');
    int id = -1;
    size_t used = 0;
    try {
      id = std::stoi(f.substr(0, c), &used);
    } catch (const std::logic_error&) {}
    if (p.kind != "k30-pty") throw InputError("--k30-fault " + f + ": needs --robots k30-pty");
    if (c == std::string::npos || used != c || !p.On(id))
      throw InputError("--k30-fault " + f + ": expected ID:FAULT with ID an agent on a robot");
    p.k30_faults[id].push_back(f.substr(c + 1));  // FAULT itself is checked by coplan-robot-sim (exit 2)
  }
  return p;
}

std::vector<std::string> AgentRobotSets(const RobotPlan& p, const std::string& pty, double step_s,
                                        double k30_baseline_ppm) {
  if (p.kind == "sim-ros2") return {"agent.pose=ros2_odometry", "agent.motion=ros2_twist", "agent.sensor=ros2_gas"};
  std::vector<std::string> v = {"agent.pose=topic", "agent.motion=topic"};
  if (p.kind != "k30-pty") {
    v.push_back("agent.sensor=topic");
    return v;
  }
  auto text = [](double x) {
    std::ostringstream o;
    o.precision(17);
    o << x;
    return o.str();
  };
  // A reply on a pty takes well under a millisecond; a step's wait (at least the schema's 0.05 s)
  // for one that does not come loses one request, not several steps' readings.
  v.insert(v.end(),
           {"agent.sensor=k30", "agent.k30.device=" + pty, "agent.k30.period_s=" + text(step_s / kK30RequestsPerStep),
            "agent.k30.timeout_s=" + text(std::max(kMinK30TimeoutS, step_s)),
            "agent.k30.baseline_ppm=" + text(k30_baseline_ppm)});
  return v;
}

std::vector<std::string> RobotSimSets(const RobotPlan& p, double mission_per_wall, double ts_s) {
  if (p.kind != "sim-ros2") return {};
  constexpr double kControlHz = 20, kCommandLagS = 0.05;  // of mission time
  std::ostringstream rate, lag;
  rate.precision(17);
  lag.precision(17);
  rate << kControlHz * mission_per_wall;
  lag << kCommandLagS / ts_s;
  return {"robot.pose_rate_hz=" + rate.str(), "robot.lag_steps=" + lag.str()};
}

std::vector<std::string> RobotSimArgs(const RobotPlan& p, const std::string& out, int id) {
  std::vector<std::string> v = {"--id", std::to_string(id)};
  if (p.kind == "k30-pty") v.insert(v.end(), {"--pty", PtyPath(out, id)});
  if (p.kind == "sim-ros2") v.insert(v.end(), {"--ros2", "--report", out + "/robot_" + std::to_string(id) + ".json"});
  if (p.k30_faults.count(id))
    for (const auto& f : p.k30_faults.at(id)) v.insert(v.end(), {"--k30-fault", f});
  return v;
}

}  // namespace coplan
