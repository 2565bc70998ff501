// coplan-mapper: the global observer over DDS; publishes MapProbe every step and FieldMap every
// runtime.map_every steps; scores against the truth and writes trace.csv and summary.json.
#include "mapper_node.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>

#include "coplan/figures.hpp"
#include "coplan/map_recorder.hpp"
#include "coplan/mapper_core.hpp"
#include "coplan/run_outputs.hpp"

namespace coplan {
namespace {

wire::FieldMap ToWireMap(const GlobalObserver& obs, int step, long long stamp) {
  const GridGeometry& g = obs.geometry();
  wire::FieldMap m;
  m.map_id = 0;
  m.step = step;
  m.stamp_ns = stamp;
  m.nx = static_cast<uint32_t>(g.nx);
  m.ny = static_cast<uint32_t>(g.ny);
  m.x0_m = g.x0;
  m.y0_m = g.y0;
  m.dx_m = g.dx;
  m.dy_m = g.dy;
  m.units = "ppm";
  m.values.assign(obs.values().begin(), obs.values().end());
  return m;
}

}  // namespace

int RunMapper(const NodeArgs& a, const std::string& out_dir, bool no_figures) {
  Node node(a, "coplan-mapper");
  const LoopOptions& lo = node.loop();
  const int nf = static_cast<int>(lo.formations.size());
  const std::vector<std::string> terms = TermList(node.scenario());
  auto truth = MakeFieldSource(node.scenario());
  MapperCore mapper(lo.observer, lo.terms);
  auto est_r = node.dds().CreateReader<wire::CenterEstimate>();
  auto par_r = node.dds().CreateReader<wire::Parameters>();
  auto status_r = node.dds().CreateReader<wire::AgentStatus>();
  auto probe_w = node.dds().CreateWriter<wire::MapProbe>();
  auto map_w = node.dds().CreateWriter<wire::FieldMap>();
  TraceWriter trace(out_dir, terms);
  MapRecorderOptions mo;
  mo.path = out_dir + "/map.nc";
  mo.scenario = node.scenario().name();
  mo.units = node.scenario().output().units();
  mo.grid = lo.observer.grid;
  mo.steps = lo.steps;
  mo.formations = nf;
  for (const auto& f : lo.formations) mo.agents += static_cast<int>(f.offsets.size());
  mo.terms = terms;
  mo.theta_truth = TruthTheta(node.scenario());
  MapRecorder rec(mo);
  const int every = node.scenario().output().snapshot_every();
  std::vector<Eigen::Vector2d> agent_pos(static_cast<size_t>(mo.agents), Eigen::Vector2d(NAN, NAN));
  std::map<int, wire::AgentStatus> last_status;
  const auto layout = AgentLayout(lo);
  auto layout_formation = [&](int id) { return id >= 0 && id < static_cast<int>(layout.size()) ? layout[id].formation : -1; };

  std::vector<CenterEstimate> est(nf);
  std::vector<ThetaVec> theta(nf, ThetaVec::Zero(static_cast<Eigen::Index>(terms.size())));
  std::vector<ThetaMat> cov(nf, ThetaMat::Identity(static_cast<Eigen::Index>(terms.size()), static_cast<Eigen::Index>(terms.size())));
  std::vector<ThetaMat> cov_robust = cov;
  std::map<int, int> lost_since;   // agent -> first step it was missing
  std::map<int, int> back_since;   // agent -> first step it was heard again after being lost
  long long missing_readings = 0;
  long long missing_estimates = 0, missing_parameters = 0, bad_parameters = 0;
  RunSummary sum;
  sum.scenario = node.scenario().name();
  sum.steps = lo.steps;
  sum.terms = terms;
  sum.theta_truth = TruthTheta(node.scenario());
  double rel_sum = 0;
  const bool tty = isatty(STDERR_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  TraceRow r;
  for (int k = 0; k < lo.steps; ++k) {
    const double t = k * lo.ts_s;
    for (int f = 0; f < nf; ++f) {
      wire::CenterEstimate we;
      if (est_r->TakeIf(&we, node.FormationInputWait(k, 0.6, k > 0), [&](const wire::CenterEstimate& x) { return x.formation_id == f && x.step == k; })) {
        est[f] = FromWire(we);
        missing_readings += static_cast<long long>(we.lost_agents.size());
        for (int32_t id : we.lost_agents) {
          lost_since.emplace(id, k);
          back_since.erase(id);
        }
        for (const auto& kv : lost_since) {
          bool missing = false;
          for (int32_t id : we.lost_agents) missing |= id == kv.first;
          if (!missing && layout_formation(kv.first) == f) back_since.emplace(kv.first, k);
        }
      } else {
        ++missing_estimates;
        if (node.MissingFormationInputIsFatal()) throw std::runtime_error("no CenterEstimate of formation " + std::to_string(f) + " for step " + std::to_string(k));
      }
      wire::Parameters wp;
      if (par_r->TakeIf(&wp, node.FormationInputWait(k, 0.6, k > 0), [&](const wire::Parameters& x) { return x.formation_id == f && x.step == k; })) {
        ThetaVec th;
        ThetaMat c, cr;
        if (static_cast<size_t>(wp.theta.size()) == terms.size() && FromWire(wp, &th, &c, &cr)) {
          theta[f] = th;
          cov[f] = c;
          cov_robust[f] = cr;
        } else {
          ++bad_parameters;
        }
      } else {
        ++missing_parameters;
        if (node.MissingFormationInputIsFatal()) throw std::runtime_error("no Parameters of formation " + std::to_string(f) + " for step " + std::to_string(k));
      }
    }
    est_r->Discard([&](const wire::CenterEstimate& x) { return x.step <= k; });
    par_r->Discard([&](const wire::Parameters& x) { return x.step <= k; });
    std::vector<FieldSample> probes(nf);
    for (int f = 0; f < nf; ++f) {
      probes[f] = mapper.Probe(est[f].center);
      wire::MapProbe p;
      p.formation_id = f;
      p.step = k;
      p.stamp_ns = node.Stamp(k);
      p.x_m = est[f].center.x();
      p.y_m = est[f].center.y();
      p.z_bar = probes[f].z;
      p.z_bar_x = probes[f].zx;
      p.z_bar_y = probes[f].zy;
      probe_w->Write(p);
    }
    // Scoring against the truth is the simulation's, not the mission's: off the critical path
    // (after the probes the planners wait for).
    const MapScore score = mapper.Score(truth.get(), t);
    // Map outputs of step k (before injection), agent positions from their status of step k.
    {
      wire::AgentStatus st;
      while (status_r->Take(&st, std::chrono::milliseconds(0))) {
        last_status[st.agent_id] = st;
        if (st.step == k && st.agent_id >= 0 && st.agent_id < mo.agents) agent_pos[st.agent_id] = Eigen::Vector2d(st.x_m, st.y_m);
      }
      std::vector<Eigen::Vector2d> centers;
      for (int f = 0; f < nf; ++f) centers.push_back(est[f].center);
      ThetaVec fused;
      CombineParameters(theta, cov, &fused);
      rec.Step(k, t, centers, agent_pos, std::vector<double>(fused.data(), fused.data() + fused.size()));
      if (k % every == 0 || k + 1 == lo.steps) rec.Snapshot(t, mapper.observer().values(), &mapper.truth_grid());
      std::fill(agent_pos.begin(), agent_pos.end(), Eigen::Vector2d(NAN, NAN));
    }
    mapper.Advance(est, theta, cov);
    for (int f = 0; f < nf; ++f) {
      r.step = k;
      r.t_s = t;
      r.formation = f;
      r.center = est[f].center;
      r.z_hat = est[f].q_now(0);
      r.z_bar = probes[f].z;
      r.error = r.z_hat - r.z_bar;
      r.rmse = score.rmse;
      r.rmse_rel = score.rmse_rel;
      r.theta.assign(theta[f].data(), theta[f].data() + theta[f].size());
      trace.Write(r);
    }
    if (k == 0) sum.rmse_initial = score.rmse;
    sum.rmse_final = score.rmse;
    sum.rmse_final_rel = score.rmse_rel;
    rel_sum += score.rmse_rel;
    if ((k + 1) % node.scenario().runtime().map_every() == 0 || k + 1 == lo.steps) map_w->Write(ToWireMap(mapper.observer(), k + 1, node.Stamp(k + 1)));
    if (tty || (k + 1) % 50 == 0 || k + 1 == lo.steps) {
      std::cerr << (tty ? "\r" : "") << "step " << k + 1 << "/" << lo.steps << " theta=";
      for (Eigen::Index i = 0; i < mapper.fused_theta().size(); ++i) std::cerr << (i ? "," : "") << mapper.fused_theta()(i);
      std::cerr << " rmse_rel=" << score.rmse_rel << (tty && k + 1 < lo.steps ? "   " : "\n");
    }
  }
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sum.rmse_rel_mean = rel_sum / lo.steps;
  SetTheta(mapper.fused_theta(), CombineRobustCovariance(theta, cov, cov_robust), &sum);
  // Agents' own counters (latest status of each).
  wire::AgentStatus s;
  while (status_r->Take(&s, std::chrono::milliseconds(0))) last_status[s.agent_id] = s;
  double missed = 0;
  for (const auto& kv : last_status) missed += kv.second.missed_steps;
  sum.extra = {{"formations", static_cast<double>(nf)},
               {"missing_estimates", static_cast<double>(missing_estimates)},
               {"missing_parameters", static_cast<double>(missing_parameters)},
               {"bad_parameters", static_cast<double>(bad_parameters)},
               {"missing_readings", static_cast<double>(missing_readings)},
               {"agent_missed_waypoints", missed},
               {"lost_agents", static_cast<double>(lost_since.size())}};
  for (const auto& kv : lost_since) {
    sum.extra.push_back({"lost_agent_" + std::to_string(kv.first) + "_from_step", static_cast<double>(kv.second)});
    if (back_since.count(kv.first)) sum.extra.push_back({"lost_agent_" + std::to_string(kv.first) + "_back_at_step", static_cast<double>(back_since[kv.first])});
  }
  trace.Flush();
  rec.Close();
  WriteSummary(out_dir, sum);
  for (const std::string& w : UnidentifiedTerms(sum)) std::cerr << "coplan-mapper: warning: " << w << "\n";
  probe_w->WaitForAcks(std::chrono::seconds(2));
  map_w->WaitForAcks(std::chrono::seconds(2));
  std::cerr << "coplan-mapper: wrote " << out_dir << "/trace.csv, summary.json and map.nc\n";
  if (node.scenario().output().figures() && !no_figures) WriteFigures(out_dir, false);
  return kExitOk;
}

}  // namespace coplan
