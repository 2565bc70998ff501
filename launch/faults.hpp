// Fault injection (--kill-agent, --restart-agent, --stop-agent, --kill-mapper, --kill-planner),
// checked against the scenario.
#pragma once
#include <map>

#include "coplan/mission_layout.hpp"

#include "launcher.hpp"

namespace coplan {

struct Faults {
  std::map<int, int> kill_at, restart_at;  // agent id -> step
  struct StopAt {
    int step = 0;
    double seconds = 0;
  };
  std::map<int, StopAt> stop_at;       // agent id -> when and how long
  int kill_mapper_at = -1;             // step
  std::map<int, int> kill_planner_at;  // formation -> step
  bool any() const {
    return !kill_at.empty() || !restart_at.empty() || !kill_planner_at.empty() || kill_mapper_at >= 0 ||
           !stop_at.empty();
  }
};

// Throws InputError naming the option on an unknown agent or formation or a malformed value, or
// on a fault the mission's mode cannot take (realtime: the mission runs in real time).
Faults ParseFaults(const LaunchArgs& a, const MissionLayout& lo, bool realtime);

}  // namespace coplan
