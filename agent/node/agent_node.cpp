// coplan-agent: one robot. Simulated sensor sampling the scenario's truth field (same seed ->
// same readings as coplan-sim), single-integrator motion toward the latest waypoint.
#include "agent_node.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>

#include "consensus_link.hpp"
#include "coplan/node.hpp"
#include "coplan/percentile.hpp"
#include "coplan/sensor.hpp"

namespace coplan {

int RunAgent(const NodeArgs& a, int id, bool rejoin, const std::string& latency_out, const std::string& share_out) {
  Node node(a, ParticipantName("agent", id));
  const LoopOptions& lo = node.loop();
  const auto layout = AgentLayout(lo);
  if (id < 0 || id >= static_cast<int>(layout.size()))
    throw InputError("--id " + std::to_string(id) + ": the scenario has agents 0.." + std::to_string(layout.size() - 1));
  const AgentRef me = layout[id];
  auto truth = MakeFieldSource(node.scenario());
  SimulatedSensor sensor(truth.get(), lo.sensor, AgentSeed(lo.seed, me.formation, me.slot));
  Eigen::Vector2d pos = InitialPositions(lo.formations[me.formation])[me.slot];
  const double lx = node.scenario().domain().lx_m(), ly = node.scenario().domain().ly_m();

  auto meas = node.dds().CreateWriter<wire::Measurement>();
  auto status = node.dds().CreateWriter<wire::AgentStatus>();
  auto wps = node.dds().CreateReader<wire::Waypoint>(nullptr, {FormationPartition(me.formation)});  // its planner only
  wire::AgentStatus st;
  st.agent_id = id;
  st.formation_id = me.formation;
  st.speed_limit_m_s = lo.agent_speed_m_s;

  int k0 = 0;
  if (rejoin) {
    // A restarted agent takes up from the latest waypoint addressed to it (transient-local),
    // catching up until no newer one is queued (sampling a simulated truth up to the current
    // step takes time while the mission goes on).
    // Only a waypoint it can use: inside the domain, and of a step of this mission (a NaN
    // position crashed the agent, a step beyond the mission made it replay noise draws for ever).
    auto mine = [&](const wire::Waypoint& x) {
      return x.agent_id == id && InsideDomain(x.x_m, x.y_m, lx, ly) && x.step >= 0 && x.step < lo.steps;
    };
    st.health = wire::kHealthRejoining;  // tells the fusion to wait for this agent again
    status->Write(st);
    wire::Waypoint w;
    if (!wps->TakeIf(&w, node.agent_timeout(), mine))
      throw std::runtime_error("rejoin: no waypoint for agent " + std::to_string(id) + " arrived");
    int replayed = 0;
    for (;;) {
      while (wps->TakeIf(&w, std::chrono::milliseconds(0), mine)) {}  // the newest queued
      const int target_step = node.realtime() ? std::max(w.step, node.NextStep()) : w.step;
      if (target_step <= k0 && replayed > 0) break;
      k0 = target_step;
      pos = Eigen::Vector2d(w.x_m, w.y_m);
      // One noise draw per step: replay the draws of the steps missed, so the stream stays aligned.
      for (; replayed < k0; ++replayed) sensor.Measure(pos.x(), pos.y(), replayed * lo.ts_s);
    }
    std::cerr << "coplan-agent " << id << ": rejoined at step " << k0 << "\n";
    st.health = wire::kHealthOk;
  }
  std::unique_ptr<ConsensusLink> consensus;
  if (lo.consensus) {
    if (rejoin) throw InputError("--rejoin: not supported in consensus mode (a share cannot catch up its neighbours' history)");
    consensus = std::make_unique<ConsensusLink>(node, id, me);
  }
  {
    // Readers of its readings and status: the fusions (central) and the mapper (status; readings
    // with the ensemble estimator); its waypoints' writer: the formation's planner.
    const int fusions = lo.consensus ? 0 : static_cast<int>(lo.formations.size());
    const bool ensemble = node.scenario().estimator().kind() == "ensemble";
    std::vector<PeerNeed> needs = {Need("Waypoint writers (the planner)", *wps, 1), Need("AgentStatus readers (fusion, mapper)", *status, fusions + 1),
                                   Need("Measurement readers (fusion, mapper)", *meas, fusions + (ensemble ? 1 : 0))};
    if (consensus)
      for (auto& n : consensus->Needs(static_cast<int>(layout.size()))) needs.push_back(std::move(n));
    node.AwaitPeers("coplan-agent " + std::to_string(id), needs);
  }
  Eigen::Vector2d target = pos;
  bool planner_heard = false, planner_lost = false;
  long long rejected_waypoints = 0;
  std::vector<double> latency_ms;
  latency_ms.reserve(static_cast<size_t>(lo.steps));
  // An agent that fell behind the mission (stopped, SIGSTOP/SIGCONT, or starved of CPU) skips
  // from step `next` to step `to`, taking the noise draws of the steps it missed (one per step,
  // so the stream stays aligned), and says it is rejoining.
  auto catch_up = [&](int next, int to) {
    std::cerr << "coplan-agent " << id << ": fell behind at step " << next << "; rejoining at step " << to << "\n";
    for (int j = next; j < to; ++j) sensor.Measure(pos.x(), pos.y(), j * lo.ts_s);
    st.health = wire::kHealthRejoining;  // tells the fusion to wait for this agent again
    st.step = to;
    status->Write(st);
    st.health = wire::kHealthOk;
  };
  for (int k = k0; k < lo.steps; ++k) {
    if (node.realtime()) {
      const int now = node.NextStep() - 1;  // the step under way
      if (now > k + 1 && now < lo.steps) {
        catch_up(k, now);
        k = now;
      }
      node.SleepUntil(k, 0.0);
    }
    node.AtStep(k);
    wire::Measurement m;
    m.agent_id = id;
    m.formation_id = me.formation;
    m.step = k;
    m.stamp_ns = node.Stamp(k);
    m.x_m = pos.x();
    m.y_m = pos.y();
    m.value = sensor.Measure(pos.x(), pos.y(), k * lo.ts_s);
    m.noise_std = lo.sensor.noise_std;
    m.valid = std::isfinite(m.value);
    const auto written = std::chrono::steady_clock::now();
    meas->Write(m);
    if (consensus) consensus->Step(k, pos, m.valid ? m.value : NAN);
    st.step = k;
    st.stamp_ns = m.stamp_ns;
    st.rejected_waypoints = static_cast<uint32_t>(rejected_waypoints + wps->refused());  // outside the domain + refused on reception
    st.x_m = pos.x();
    st.y_m = pos.y();
    status->Write(st);
    // The truth of the next step is simulated now, while the waypoint is awaited, not after the
    // tick (in real time that cost would fall inside the fusion's deadline).
    truth->Prepare((k + 1) * lo.ts_s);
    // Waypoint for k+1: in lockstep wait for it; in realtime take it if it came by the next tick.
    wire::Waypoint w;
    // The waypoint of k+1, or a newer one (this agent fell behind: the mission went on); never
    // one outside the domain (InsideDomain is false for a NaN too): it is dropped and counted,
    // so it neither moves the agent nor stands in for the planner's (nor makes it skip ahead).
    wps->Discard([&](const wire::Waypoint& x) {
      if (x.agent_id != id || InsideDomain(x.x_m, x.y_m, lx, ly)) return false;
      if (IsPowerOfTen(++rejected_waypoints))
        std::cerr << "coplan-agent " << id << ": a waypoint for step " << x.step << " at (" << x.x_m << ", " << x.y_m
                  << ") is outside the domain [0, " << lx << "] x [0, " << ly << "]: not followed; " << rejected_waypoints << " so far\n";
      return true;
    });
    auto mine = [&](const wire::Waypoint& x) { return x.agent_id == id && x.step >= k + 1 && InsideDomain(x.x_m, x.y_m, lx, ly); };
    const auto wait = node.realtime() ? node.WaitFor(k, 1.0) : node.WaitFor(k, 0);
    // Consensus: once the planner has been heard, it gets the agent timeout; then the agent plans
    // for itself (its shadow of the planner).
    // (twice: the planner may itself be waiting out a silent mapper for one agent timeout)
    const auto wp_wait = consensus && planner_heard && !node.realtime() ? 2 * node.agent_timeout() : wait;
    const bool got_wp = !planner_lost && wps->TakeIf(&w, wp_wait, mine);
    const Eigen::Vector2d shadow = consensus ? consensus->ShadowWaypoint(k) : Eigen::Vector2d::Zero();
    if (got_wp && !node.realtime()) {
      while (wps->TakeIf(&w, std::chrono::milliseconds(0), mine)) {}  // the newest queued
      if (w.step > k + 1) {
        catch_up(k + 1, w.step);
        k = w.step - 1;  // the move below is this waypoint's; the next reading is of its step
      }
    }
    if (got_wp) {
      planner_heard = true;
      latency_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - written).count());
      target = Eigen::Vector2d(w.x_m, w.y_m);
    } else if (consensus && planner_heard) {
      if (!planner_lost) std::cerr << "coplan-agent " << id << ": planner silent at step " << k << ", planning locally\n";
      planner_lost = true;
      target = shadow;
      ++st.missed_steps;
    } else {
      ++st.missed_steps;
      if (!node.realtime()) throw std::runtime_error("no waypoint for step " + std::to_string(k + 1) + " within runtime.step_timeout_s");
    }
    // Drop waypoints of steps already past (others' or stale ones).
    wps->Discard([&](const wire::Waypoint& x) { return x.agent_id != id || x.step <= k + 1; });
    pos = MoveToward(pos, target, lo.agent_speed_m_s, lo.ts_s);
  }
  if (!latency_out.empty()) {
    std::ofstream f(latency_out);
    if (!f) throw std::runtime_error("--latency-out " + latency_out + ": cannot write");
    const size_t n = latency_ms.size();
    const double p50 = Percentile(latency_ms, 50), p99 = Percentile(latency_ms, 99), mx = Percentile(latency_ms, 100);
    f << "{\"agent_id\": " << id << ", \"mode\": \"" << (node.realtime() ? "realtime" : "lockstep") << "\", \"samples\": " << n
      << ", \"p50_ms\": " << p50 << ", \"p99_ms\": " << p99 << ", \"max_ms\": " << mx << "}\n";
  }
  if (consensus && !share_out.empty()) consensus->WriteSummary(share_out);
  st.health = wire::kHealthOk;
  status->Write(st);
  meas->WaitForAcks(std::chrono::seconds(2));
  status->WaitForAcks(std::chrono::seconds(2));
  return kExitOk;
}

}  // namespace coplan
