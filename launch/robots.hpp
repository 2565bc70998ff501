// coplan-launch --robots: which agents run on robots and what stands in for them.
//   sim       one coplan-robot-sim per agent; the agents read coplan/SensorReading and
//             coplan/Pose and write coplan/MotionGoal (agent.sensor/pose/motion = topic)
//   sim-ros2  the same on ROS 2's robot topics: each robot's nav_msgs/Odometry and
//             olfaction_msgs/GasSensor in, geometry_msgs/Twist out (agent.pose = ros2_odometry,
//             agent.sensor = ros2_gas, agent.motion = ros2_twist; coplan-robot-sim --ros2)
//   k30-pty   the same as sim, with the readings served by each coplan-robot-sim as a K30 on a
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
  bool Starts() const { return kind == "sim" || kind == "sim-ros2" || kind == "k30-pty"; }
};

// spec as above; faults "ID:FAULT" (FAULT as coplan-robot-sim --k30-fault takes it; k30-pty
// only). Throws InputError naming the option and the value.
RobotPlan ParseRobots(const std::string& spec, const std::vector<std::string>& faults, int agents, bool realtime);

// The scenario overrides of an agent on a robot (given before the user's --set, which win).
// k30-pty: the agent's K30 is the robot's pty at `pty`, asked twice a step and waited for a step
// (step_s: a step's wall-clock length), with the stand-in's baseline subtracted.
std::vector<std::string> AgentRobotSets(const RobotPlan& p, const std::string& pty, double step_s,
                                        double k30_baseline_ppm);
// The overrides of a sim-ros2 robot (before the user's --set): a ROS 2 base follows the Twists
// its agent sends with every odometry message, so its odometry rate and command lag are a
// control loop's, the same in mission time whatever runtime.rate: 20 Hz and 50 ms (the robot.*
// defaults, 20 Hz of the wall clock and a step's lag, are a goal controller's). mission_per_wall:
// mission seconds per wall second (runtime.rate); ts_s the step.
std::vector<std::string> RobotSimSets(const RobotPlan& p, double mission_per_wall, double ts_s);
// coplan-robot-sim's own arguments for agent `id` (its --id, its K30 pty and faults, --ros2 and its
// report DIR/robot_<id>.json), the mission's outputs in `out`.
std::vector<std::string> RobotSimArgs(const RobotPlan& p, const std::string& out, int id);

}  // namespace coplan
