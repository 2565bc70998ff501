// coplan-fusion: the cooperative KF + RLS of one formation over DDS.
#include "fusion_node.hpp"

#include <cmath>
#include <map>
#include <iostream>
#include <limits>
#include <set>

#include "coplan/formation_fusion.hpp"

namespace coplan {

int RunFusion(const NodeArgs& a, int formation) {
  Node node(a, ParticipantName("fusion", formation));
  const LoopOptions& lo = node.loop();
  CheckFormation(lo, formation);
  const std::vector<int> ids = AgentsOf(lo, formation);
  const std::vector<std::string> terms = TermList(node.scenario());
  FormationFusion fusion(lo.kf, lo.terms, lo.rls);
  auto meas = node.dds().CreateReader<wire::Measurement>();
  auto status = node.dds().CreateReader<wire::AgentStatus>();
  auto est_w = node.dds().CreateWriter<wire::CenterEstimate>();
  auto par_w = node.dds().CreateWriter<wire::Parameters>();
  const int agents = static_cast<int>(AgentLayout(lo).size()), formations = static_cast<int>(lo.formations.size());
  node.AwaitPeers("coplan-fusion " + std::to_string(formation),
                  {Need("Measurement writers (the agents)", *meas, agents), Need("AgentStatus writers (the agents)", *status, agents),
                   Need("CenterEstimate readers (the mapper and planners)", *est_w, 1 + formations),
                   Need("Parameters readers (the mapper)", *par_w, 1)});

  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector2d> pos(ids.size());
  std::vector<double> val(ids.size());
  std::set<int> lost;   // agents given up on (lockstep): not waited for again until they speak
  std::set<int> heard;  // agents heard at least once: only those are given up on after agent_timeout
  long long late = 0;
  long long conflicts = 0;  // second readings of an (agent, step) that differ from the first
  // The readings taken at the last steps, to tell a late second reading from a repeat.
  constexpr int kConflictSteps = 8;
  struct Taken {
    std::vector<Eigen::Vector2d> pos;
    std::vector<double> val;
    std::vector<bool> have;
  };
  std::map<int, Taken> taken;
  bool identifiable = true;  // the filter's verdict at the last step (logged when it changes)
  for (int k = 0; k < lo.steps; ++k) {
    node.AtStep(k);
    std::fill(pos.begin(), pos.end(), Eigen::Vector2d(nan, nan));
    std::fill(val.begin(), val.end(), nan);
    std::vector<bool> have(ids.size(), false);
    size_t got = 0;
    auto slot_of = [&](int agent) -> int {
      for (size_t i = 0; i < ids.size(); ++i)
        if (ids[i] == agent) return static_cast<int>(i);
      return -1;
    };
    auto want = [&](const wire::Measurement& m) { return m.formation_id == formation && m.step == k; };
    // A second reading of (agent, step): the first stands; one that differs is a conflict.
    auto count_conflict = [&](const wire::Measurement& m, const Eigen::Vector2d& p, double v) {
      const bool same = m.x_m == p.x() && m.y_m == p.y() && (m.valid ? m.value == v : std::isnan(v));
      if (!same && ++conflicts == 1)
        std::cerr << "coplan-fusion " << formation << ": agent " << m.agent_id << " step " << m.step << ": a second, different reading (first kept; counted)\n";
    };
    // A lost agent announcing that it rejoins (AgentStatus.health = rejoining) is waited for again.
    {
      wire::AgentStatus st;
      while (status->Take(&st, std::chrono::milliseconds(0)))
        if (st.formation_id == formation && st.health == wire::kHealthRejoining && lost.erase(st.agent_id))
          std::cerr << "coplan-fusion " << formation << ": agent " << st.agent_id << " is rejoining\n";
    }
    // Lockstep: wait for every live agent, lost ones only briefly; realtime: until the deadline.
    while (got < ids.size()) {
      const bool only_lost_missing = [&] {
        for (size_t i = 0; i < ids.size(); ++i)
          if (!have[i] && !lost.count(ids[i])) return false;
        return true;
      }();
      // An agent not yet heard from may still be starting: it gets the step timeout.
      bool unheard_missing = false;
      for (size_t i = 0; i < ids.size(); ++i) unheard_missing |= !have[i] && !heard.count(ids[i]);
      std::chrono::milliseconds wait = node.realtime()        ? node.WaitFor(k, 0.35)
                                       : only_lost_missing    ? std::chrono::milliseconds(0)
                                       : unheard_missing      ? node.WaitFor(k, 0)
                                                              : node.agent_timeout();
      wire::Measurement m;
      if (!meas->TakeIf(&m, wait, want)) break;
      const int i = slot_of(m.agent_id);
      if (i < 0) continue;
      if (have[i]) {
        count_conflict(m, pos[i], val[i]);
        continue;
      }
      have[i] = true;
      ++got;
      heard.insert(m.agent_id);
      lost.erase(m.agent_id);
      if (m.valid) {
        pos[i] = Eigen::Vector2d(m.x_m, m.y_m);
        val[i] = m.value;
      } else {
        pos[i] = Eigen::Vector2d(m.x_m, m.y_m);
      }
    }
    meas->Discard([&](const wire::Measurement& m) { return m.formation_id != formation; });
    // A lost agent that speaks again (a restarted agent rejoining) is waited for from now on.
    meas->ForEach([&](const wire::Measurement& m) {
      if (lost.erase(m.agent_id)) std::cerr << "coplan-fusion " << formation << ": agent " << m.agent_id << " is back (step " << m.step << ")\n";
    });
    // Second readings still queued of this step or of the last kConflictSteps (they came after
    // the step had all it waited for): compared with the readings taken.
    taken[k] = {pos, val, have};
    while (!taken.empty() && taken.begin()->first < k - kConflictSteps) taken.erase(taken.begin());
    meas->ForEach([&](const wire::Measurement& m) {
      const auto t = taken.find(m.step);
      const int i = t == taken.end() ? -1 : slot_of(m.agent_id);
      if (i >= 0 && t->second.have[i]) count_conflict(m, t->second.pos[i], t->second.val[i]);
    });
    late += static_cast<long long>(meas->Discard([&](const wire::Measurement& m) { return m.step <= k; }));
    std::vector<int32_t> lost_now;
    for (size_t i = 0; i < ids.size(); ++i) {
      if (have[i]) continue;
      lost_now.push_back(ids[i]);
      if (!lost.count(ids[i]) && !node.realtime())
        std::cerr << "coplan-fusion " << formation << ": agent " << ids[i] << " silent at step " << k << ", going on without it\n";
      if (!node.realtime()) lost.insert(ids[i]);
    }
    fusion.Step(pos, val);
    ReportIdentifiability("coplan-fusion " + std::to_string(formation), fusion.kf(), k, &identifiable);
    if (!fusion.kf().initialized()) continue;  // no reading yet (real time): nothing to publish for step k
    const KfStatus& ks = fusion.kf().status();
    wire::CenterEstimate we = ToWire(fusion.estimate(), formation, k, node.Stamp(k),
                                     static_cast<uint32_t>(ks.rejected_gate + ks.rejected_nonfinite), lost_now);
    we.refused_readings = static_cast<uint32_t>(meas->refused());
    we.conflicting_readings = static_cast<uint32_t>(conflicts);
    if (!est_w->Write(we)) std::cerr << "coplan-fusion " << formation << ": CenterEstimate write failed at step " << k << "\n";
    if (!par_w->Write(ToWire(fusion.rls(), terms, formation, k, node.Stamp(k))))
      std::cerr << "coplan-fusion " << formation << ": Parameters write failed at step " << k << "\n";
  }
  est_w->WaitForAcks(std::chrono::seconds(2));
  par_w->WaitForAcks(std::chrono::seconds(2));
  if (late > 0) std::cerr << "coplan-fusion " << formation << ": " << late << " late measurement(s) dropped\n";
  return kExitOk;
}

}  // namespace coplan
