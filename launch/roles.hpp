// The roles of a mission's processes: each is a program coplan-<name>.
#pragma once
#include <string>

namespace coplan {

enum class Role { kMapper, kFusion, kPlanner, kRobotSim, kAgent };

// "mapper", "fusion", "planner", "robot-sim", "agent": the program coplan-<name> and the
// hosts file's ROLE.
const char* RoleName(Role r);
// False for a name that is none of them.
bool ParseRole(const std::string& name, Role* r);
// The names, for a message: "agent, fusion, planner, mapper, robot-sim".
const char* KnownRoles();
// The role in the process's DDS participant and security identity ("robot" for the stand-in).
const char* IdentityRole(Role r);
// The agents and their robots run on the agents' DDS vendor (--dds mixed).
inline bool AgentSide(Role r) { return r == Role::kAgent || r == Role::kRobotSim; }

}  // namespace coplan
