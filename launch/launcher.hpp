#pragma once
#include <string>
#include <vector>

#include "coplan/node.hpp"

namespace coplan {

struct LaunchArgs {
  std::string config, out;
  std::vector<std::string> overrides;
  std::string dds = "fast";  // fast | cyclone | mixed (agents on Cyclone, the rest on Fast DDS)
  std::string mode;          // lockstep | realtime (default: runtime.mode)
  int domain = 0;
  bool no_figures = false;
  std::vector<std::string> kill_agents;     // "ID@STEP": SIGKILL agent ID once it reports STEP
  std::vector<std::string> restart_agents;  // "ID@STEP": restart agent ID (--rejoin) once its formation reaches STEP
};

// Starts every process of the scenario, forwards SIGINT/SIGTERM, reaps the children; exit 0 when
// the mapper finished and no core process failed (a killed agent is reported, not a failure).
int RunLaunch(const LaunchArgs& a);

}  // namespace coplan
