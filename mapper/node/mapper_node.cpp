// coplan-mapper: the global observer over DDS; publishes MapProbe every step and FieldMap every
// runtime.map_every steps; scores against the truth and writes trace.csv and summary.json.
#include "mapper_node.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <algorithm>
#include <map>
#include <numeric>

#include "coplan/figures.hpp"
#include "coplan/map_recorder.hpp"
#include "coplan/mapper_stage.hpp"
#include "coplan/outage_log.hpp"
#include "coplan/run_outputs.hpp"

namespace coplan {
namespace {

wire::FieldMap ToWireMap(const MapperStage& stage, const std::string& units, int step, long long stamp) {
  const GridGeometry& g = stage.grid();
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
  m.units = units;
  m.values.assign(stage.map().begin(), stage.map().end());
  m.std_values.assign(stage.map_std().begin(), stage.map_std().end());
  return m;
}

// The ensemble's input of step k: the Measurement of every agent the fusion used (those not in
// its lost_agents), in agent-id order as coplan-sim feeds them. A reading that does not arrive
// within `wait` is counted, not fatal (the fusion had it: it is late on this link only).
std::vector<RawReading> CollectReadings(Reader<wire::Measurement>* r, int k, const std::vector<int>& expected,
                                        std::chrono::milliseconds wait, long long* missing, long long* invalid) {
  std::vector<RawReading> out;
  for (int id : expected) {
    wire::Measurement m;
    if (!r->TakeIf(&m, wait, [&](const wire::Measurement& x) { return x.agent_id == id && x.step == k; })) {
      ++*missing;
      continue;
    }
    if (!m.valid) {
      ++*invalid;
      continue;
    }
    out.push_back({m.x_m, m.y_m, m.value, ReadingNoiseStd(m.noise_std)});
  }
  r->Discard([&](const wire::Measurement& x) { return x.step <= k; });
  return out;
}

}  // namespace

int RunMapper(const NodeArgs& a, const std::string& out_dir, bool no_figures) {
  Node node(a, ParticipantName("mapper", 0));
  const LoopOptions& lo = node.loop();
  const int nf = static_cast<int>(lo.formations.size());
  const std::vector<std::string> terms = TermList(node.scenario());
  auto truth = MakeFieldSource(node.scenario());
  MapperStage mapper(MapperStageFor(lo));
  const bool ensemble = mapper.takes_readings();  // ensemble or source: fed the agents' Measurements
  const bool info = lo.planner.law == MotionLaw::kInfo;
  auto est_r = node.dds().CreateReader<wire::CenterEstimate>();
  auto par_r = node.dds().CreateReader<wire::Parameters>();
  auto status_r = node.dds().CreateReader<wire::AgentStatus>();
  auto probe_w = node.dds().CreateWriter<wire::MapProbe>();
  std::unique_ptr<Reader<wire::Measurement>> meas_r;
  if (ensemble) meas_r = node.dds().CreateReader<wire::Measurement>();
  auto map_w = node.dds().CreateWriter<wire::FieldMap>();
  {
    const int agents = static_cast<int>(AgentLayout(lo).size());
    const int est_writers = lo.consensus ? agents : nf;  // one fusion per formation, or (consensus) every agent
    std::vector<PeerNeed> needs = {Need("CenterEstimate writers", *est_r, est_writers), Need("Parameters writers", *par_r, est_writers),
                                   Need("AgentStatus writers (the agents)", *status_r, agents),
                                   Need("MapProbe readers (the planners)", *probe_w, nf)};
    if (meas_r) needs.push_back(Need("Measurement writers (the agents)", *meas_r, agents));
    node.AwaitPeers("coplan-mapper", needs);
  }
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
  mo.with_std = ensemble;
  MapRecorder rec(mo);
  const int every = node.scenario().output().snapshot_every();
  std::vector<Eigen::Vector2d> agent_pos(static_cast<size_t>(mo.agents), Eigen::Vector2d(NAN, NAN));
  std::map<int, wire::AgentStatus> last_status;
  const auto layout = AgentLayout(lo);

  std::vector<CenterEstimate> est(nf);
  std::vector<ThetaVec> theta(nf, ThetaVec::Zero(static_cast<Eigen::Index>(terms.size())));
  std::vector<ThetaMat> cov(nf, ThetaMat::Identity(static_cast<Eigen::Index>(terms.size()), static_cast<Eigen::Index>(terms.size())));
  std::vector<ThetaMat> cov_robust = cov;
  // Real time: a reading late by a scheduling stall is dropped while its agent lives; a lone miss
  // is no outage, three in a row are (a stall can make that too: the longest outage is reported).
  constexpr int kRealtimeOutageSteps = 3;
  OutageLog outages(node.realtime() ? kRealtimeOutageSteps : 1);
  std::vector<std::vector<int>> formation_agents(nf);
  for (size_t id = 0; id < layout.size(); ++id)
    if (layout[id].formation >= 0 && layout[id].formation < nf) formation_agents[layout[id].formation].push_back(static_cast<int>(id));
  long long missing_readings = 0;
  long long missing_estimates = 0, missing_parameters = 0, bad_parameters = 0;
  long long missing_measurements = 0, invalid_measurements = 0;
  std::vector<std::vector<int>> lost_now(nf);
  std::vector<double> fusion_refused(nf, 0), fusion_conflicts(nf, 0);  // the fusions' counts, latest per formation
  RunSummary sum;
  sum.scenario = node.scenario().name();
  sum.estimator = node.scenario().estimator().kind();
  sum.score_mask = ScoreMask(node.scenario());
  sum.steps = lo.steps;
  sum.terms = terms;
  sum.theta_truth = TruthTheta(node.scenario());
  double rel_sum = 0;
  const bool tty = isatty(STDERR_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  TraceRow r;
  // SIGTERM / SIGINT (the launcher stopping the run): the step under way is abandoned, and the
  // outputs of the steps done are written, the summary saying where the run stopped.
  InstallStopHandler();
  int interrupted_at = -1;
  for (int k = 0; k < lo.steps; ++k) {
    node.AtStep(k);
    if (StopRequested()) {
      interrupted_at = k;
      break;
    }
    const double t = k * lo.ts_s;
    for (int f = 0; f < nf; ++f) {
      wire::CenterEstimate we;
      if (est_r->TakeIf(&we, node.FormationInputWait(k, 0.6, k > 0), [&](const wire::CenterEstimate& x) { return x.formation_id == f && x.step == k; })) {
        est[f] = FromWire(we);
        fusion_refused[f] = we.refused_readings;
        fusion_conflicts[f] = we.conflicting_readings;
        lost_now[f].assign(we.lost_agents.begin(), we.lost_agents.end());
        missing_readings += static_cast<long long>(we.lost_agents.size());
        outages.Observe(k, formation_agents[f], lost_now[f]);
      } else {
        ++missing_estimates;
        if (StopRequested()) break;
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
        if (StopRequested()) break;
        if (node.MissingFormationInputIsFatal()) throw std::runtime_error("no Parameters of formation " + std::to_string(f) + " for step " + std::to_string(k));
      }
    }
    if (StopRequested()) {
      interrupted_at = k;
      break;
    }
    est_r->Discard([&](const wire::CenterEstimate& x) { return x.step <= k; });
    par_r->Discard([&](const wire::Parameters& x) { return x.step <= k; });
    std::vector<FieldSample> probes(nf);
    std::vector<wire::MapProbe> wire_probes(nf);
    for (int f = 0; f < nf; ++f) {
      probes[f] = mapper.Probe(est[f].center);
      wire::MapProbe& p = wire_probes[f];
      p.formation_id = f;
      p.step = k;
      p.stamp_ns = node.Stamp(k);
      p.x_m = est[f].center.x();
      p.y_m = est[f].center.y();
      p.z_bar = probes[f].z;
      p.z_bar_x = probes[f].zx;
      p.z_bar_y = probes[f].zy;
      if (!info) probe_w->Write(p);  // info: published once the step's analysis chose the target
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
      ThetaVec fused;  // theta-hat the map of step k was advanced with (as coplan-sim records it)
      if (ensemble) fused = mapper.theta();
      else CombineParameters(theta, cov, &fused);
      rec.Step(k, t, centers, agent_pos, std::vector<double>(fused.data(), fused.data() + fused.size()));
      if (k % every == 0 || k + 1 == lo.steps) rec.Snapshot(t, mapper.map(), &mapper.truth_grid(), &mapper.map_std());
      std::fill(agent_pos.begin(), agent_pos.end(), Eigen::Vector2d(NAN, NAN));
    }
    std::vector<RawReading> readings;
    if (ensemble) {
      std::vector<int> expected;
      for (int f = 0; f < nf; ++f)
        for (int id : AgentsOf(lo, f))
          if (std::find(lost_now[f].begin(), lost_now[f].end(), id) == lost_now[f].end()) expected.push_back(id);
      readings = CollectReadings(meas_r.get(), k, expected, node.realtime() ? node.WaitFor(k, 0.6) : node.agent_timeout(),
                                 &missing_measurements, &invalid_measurements);
    }
    mapper.Advance(est, theta, cov, readings);
    if (ensemble) {
      const ThetaVec th = mapper.theta();
      for (int f = 0; f < nf; ++f) theta[f] = th;
    }
    for (int f = 0; info && f < nf; ++f) {
      const Eigen::Vector2d target = mapper.InfoTarget(est[f].center);
      wire_probes[f].has_target = true;
      wire_probes[f].target_x_m = target.x();
      wire_probes[f].target_y_m = target.y();
      probe_w->Write(wire_probes[f]);
    }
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
    if ((k + 1) % node.scenario().runtime().map_every() == 0 || k + 1 == lo.steps) map_w->Write(ToWireMap(mapper, node.scenario().output().units(), k + 1, node.Stamp(k + 1)));
    if (tty || (k + 1) % 50 == 0 || k + 1 == lo.steps) {
      std::cerr << (tty ? "\r" : "") << "step " << k + 1 << "/" << lo.steps << " theta=";
      const ThetaVec th = mapper.theta();
      for (Eigen::Index i = 0; i < th.size(); ++i) std::cerr << (i ? "," : "") << th(i);
      std::cerr << " rmse_rel=" << score.rmse_rel << (tty && k + 1 < lo.steps ? "   " : "\n");
    }
  }
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int steps_done = interrupted_at >= 0 ? interrupted_at : lo.steps;
  sum.rmse_rel_mean = steps_done > 0 ? rel_sum / steps_done : NAN;
  SetTheta(mapper.theta(), mapper.theta_covariance(theta, cov, cov_robust), &sum);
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
               {"lost_agents", static_cast<double>(outages.outages().size())}};
  // Samples refused on reception (inbound.hpp), per topic: the mapper's, and the agents' waypoints.
  double agent_rejected = 0;
  for (const auto& kv : last_status) agent_rejected += kv.second.rejected_waypoints;
  sum.extra.insert(sum.extra.end(), {{"refused_CenterEstimate", static_cast<double>(est_r->refused())},
                                     {"refused_Parameters", static_cast<double>(par_r->refused())},
                                     {"refused_AgentStatus", static_cast<double>(status_r->refused())},
                                     {"agent_rejected_waypoints", agent_rejected},
                                     {"fusion_refused_Measurement", std::accumulate(fusion_refused.begin(), fusion_refused.end(), 0.0)},
                                     {"fusion_conflicting_readings", std::accumulate(fusion_conflicts.begin(), fusion_conflicts.end(), 0.0)}});
  if (meas_r) sum.extra.push_back({"refused_Measurement", static_cast<double>(meas_r->refused())});
  // The mapper's refusals per reason: refused_<Topic>_<reason> (stale, future, or the field).
  auto per_reason = [&](const char* topic, const std::map<std::string, long long>& reasons) {
    for (const auto& [why, n] : reasons) sum.extra.push_back({std::string("refused_") + topic + "_" + why, static_cast<double>(n)});
  };
  per_reason("CenterEstimate", est_r->refused_reasons());
  per_reason("Parameters", par_r->refused_reasons());
  per_reason("AgentStatus", status_r->refused_reasons());
  if (meas_r) per_reason("Measurement", meas_r->refused_reasons());
  AppendHoldout(mapper.holdout(), &sum);
  if (interrupted_at >= 0) sum.extra.push_back({"interrupted_at_step", static_cast<double>(interrupted_at)});
  if (ensemble) {
    AppendEstimatorStatus(mapper, &sum);
    sum.extra.push_back({"missing_measurements", static_cast<double>(missing_measurements)});
    sum.extra.push_back({"invalid_measurements", static_cast<double>(invalid_measurements)});
  }
  for (const auto& kv : outages.outages()) {
    const std::string id = "lost_agent_" + std::to_string(kv.first);
    sum.extra.push_back({id + "_from_step", static_cast<double>(kv.second.from_step)});
    if (kv.second.back_step >= 0) sum.extra.push_back({id + "_back_at_step", static_cast<double>(kv.second.back_step)});
    sum.extra.push_back({id + "_outages", static_cast<double>(kv.second.outages)});
  }
  trace.Flush();
  rec.Close();
  WriteSummary(out_dir, sum);
  if (interrupted_at >= 0) {  // no acknowledgements awaited, no figures: the launcher's grace is short
    std::cerr << "coplan-mapper: interrupted at step " << interrupted_at << "; wrote " << out_dir
              << "/trace.csv, summary.json and map.nc of the steps before it\n";
    return kExitRuntime;
  }
  for (const std::string& w : UnidentifiedTerms(sum)) std::cerr << "coplan-mapper: warning: " << w << "\n";
  probe_w->WaitForAcks(std::chrono::seconds(2));
  map_w->WaitForAcks(std::chrono::seconds(2));
  std::cerr << "coplan-mapper: wrote " << out_dir << "/trace.csv, summary.json and map.nc\n";
  if (node.scenario().output().figures() && !no_figures) WriteFigures(out_dir, false);
  if (const std::string why = ScoreFailure(sum); !why.empty()) {
    std::cerr << "coplan-mapper: error: " << why << "\n";
    return kExitRuntime;
  }
  return kExitOk;
}

}  // namespace coplan
