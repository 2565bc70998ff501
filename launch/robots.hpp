// coplan-launch --robots: which agents run on robots and what stands in for them.
//   sim       one coplan-robot-sim per agent; the agents read coplan/SensorReading and
//             coplan/Pose and write coplan/MotionGoal (agent.sensor/pose/motion = topic)
//   k30-pty   the same, with the readings served by each coplan-robot-sim as a K30 on a
//             pseudo-terminal that the agent's serial driver reads (agent.sensor = k30)
//   external  nothing started: the agents wait for a robot stack of the user's on the topics
// A ":IDS" suffix (comma-separated agent ids) puts only those agents on robots, the others
// simulated as usual: a mixed team.
#pragma once
#include <map>
#include <set>
#include <string>
#include <vector>

#include "coplan/mission.hpp"

namespace coplan {

struct RobotPlan {
  std::string kind;                                    // empty: no robots
  std::set<int> agents;                                // the agents on robots
  std::map<int, std::vector<std::string>> k30_faults;  // agent -> coplan-robot-sim --k30-fault specs
  bool On(int agent) const { return agents.count(agent) > 0; }
  bool Starts() const { return kind == "sim" || kind == "k30-pty"; }
};

// spec as above; faults "ID:FAULT" (FAULT as coplan-robot-sim --k30-fault takes it; k30-pty
// only). Throws InputError naming the option and the value.
RobotPlan ParseRobots(const std::string& spec, const std::vector<std::string>& faults, int agents, bool realtime);

// The scenario overrides of an agent on a robot (given before the user's --set, which win).
// k30-pty: the agent's K30 is the robot's pty at `pty`, asked twice a step and waited for a step
// (step_s: a step's wall-clock length), with the stand-in's baseline subtracted.
std::vector<std::string> AgentRobotSets(const RobotPlan& p, const std::string& pty, double step_s,
                                        double k30_baseline_ppm);

}  // namespace coplan
