#include "faults.hpp"

#include <string>

#include "coplan/process.hpp"

#include "processes.hpp"

namespace coplan {

namespace {

bool ParseAt(const std::string& s, int* id, int* step) {
  const size_t at = s.find('@');
  if (at == std::string::npos) return false;
  try {
    *id = std::stoi(s.substr(0, at));
    *step = std::stoi(s.substr(at + 1));
  } catch (...) {
    return false;
  }
  return *id >= 0 && *step >= 0;
}

}  // namespace

Faults ParseFaults(const LaunchArgs& a, const MissionLayout& lo, bool realtime) {
  const int agents = static_cast<int>(AgentLayout(lo).size());
  Faults f;
  auto agent_at = [&](const std::string& option, const std::string& s, std::map<int, int>* into) {
    int id, step;
    if (!ParseAt(s, &id, &step) || id >= agents)
      throw InputError(option + " " + s + ": expected ID@STEP with a known agent id");
    (*into)[id] = step;
  };
  for (const auto& s : a.kill_agents) agent_at("--kill-agent", s, &f.kill_at);
  for (const auto& s : a.stop_agents) {
    int id = -1;
    Faults::StopAt st;
    const size_t colon = s.rfind(':');
    const bool ok = colon != std::string::npos && ParseAt(s.substr(0, colon), &id, &st.step) && id < agents &&
                    ParseNumber(s.substr(colon + 1), &st.seconds) && st.seconds > 0 && st.seconds <= 3600;
    if (!ok)
      throw InputError("--stop-agent " + s +
                       ": expected ID@STEP:SECONDS with a known agent id and 0 < SECONDS <= 3600");
    f.stop_at[id] = st;
  }
  if (lo.replicated && a.kill_mapper >= 0 && !a.recorder)
    throw InputError(
        "--kill-mapper: a replicated mission (estimator.kind = ensemble, fusion.mode = consensus) runs "
        "no mapper unless --recorder: every agent maps");
  if (lo.replicated && !realtime && !a.restart_agents.empty())
    throw InputError(
        "--restart-agent: a replicated agent takes up a running mission in real time only (lockstep: "
        "runtime.mode = realtime, or --mode realtime)");
  f.kill_mapper_at = a.kill_mapper;
  for (const auto& s : a.kill_planners) {
    int fo, step;
    if (!ParseAt(s, &fo, &step) || fo >= static_cast<int>(lo.formations.size()))
      throw InputError("--kill-planner " + s + ": expected F@STEP with a known formation");
    if (!lo.consensus)
      throw InputError(
          "--kill-planner " + s +
          ": only in consensus mode (fusion.mode = consensus), where agents fall back to planning locally");
    f.kill_planner_at[fo] = step;
  }
  for (const auto& s : a.restart_agents) agent_at("--restart-agent", s, &f.restart_at);
  return f;
}

}  // namespace coplan
