// Which agents were lost, from which step, and when they were heard again: the summary's
// lost_agent_<id>_from_step / _back_at_step / _outages. Pure (std only).
//
// A reading missing at one step is not yet a lost agent. In lockstep the fusion has already
// waited runtime.agent_timeout_s for it, so one missing step is an outage. In real time a
// reading that misses its deadline by a scheduling stall is dropped (counted in
// missing_readings) while the agent is alive; only a run of `min_steps` consecutive missing
// steps is an outage, dated from its first missing step. Of several outages of one agent the
// longest is reported (a killed agent's, not a stall's), with the number of outages.
#pragma once

#include <map>
#include <vector>

namespace coplan {

class OutageLog {
 public:
  explicit OutageLog(int min_steps) : min_steps_(min_steps < 1 ? 1 : min_steps) {}

  // The fusion's report for one formation at step k: its agents, and those missing.
  void Observe(int k, const std::vector<int>& agents, const std::vector<int>& missing);

  struct Outage {
    int from_step = -1;  // first missing step of the longest outage
    int back_step = -1;  // first step heard after it (-1: not heard again)
    int outages = 0;     // outages in the run (a rejoined agent can be lost again)
  };
  // Agents that had at least one outage, by id (an outage still going on lasts to the last
  // step observed).
  std::map<int, Outage> outages() const;

 private:
  struct Agent {
    int start = -1;     // first step of the current run of missing steps, -1 when heard
    bool lost = false;  // the current run is an outage
    Outage longest;     // among the ended outages
    int outages = 0;
  };
  int min_steps_;
  int last_k_ = -1;
  std::map<int, Agent> agents_;
};

}  // namespace coplan
