#include "roles.hpp"

namespace coplan {

namespace {
constexpr Role kRoles[] = {Role::kMapper, Role::kFusion, Role::kPlanner, Role::kRobotSim, Role::kAgent};
}  // namespace

const char* RoleName(Role r) {
  switch (r) {
    case Role::kMapper:
      return "mapper";
    case Role::kFusion:
      return "fusion";
    case Role::kPlanner:
      return "planner";
    case Role::kRobotSim:
      return "robot-sim";
    case Role::kAgent:
      return "agent";
  }
  return "?";
}

bool ParseRole(const std::string& name, Role* r) {
  for (Role k : kRoles)
    if (name == RoleName(k)) {
      *r = k;
      return true;
    }
  return false;
}

const char* KnownRoles() { return "agent, fusion, planner, mapper, robot-sim"; }

const char* IdentityRole(Role r) { return r == Role::kRobotSim ? "robot" : RoleName(r); }

}  // namespace coplan
