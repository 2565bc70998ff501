// coplan-mapper: the global observer over DDS; publishes MapProbe every step and FieldMap every
// runtime.map_every steps; scores against the truth and writes trace.csv and summary.json.
#include "mapper_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <numeric>

#include "coplan/fusion_wire.hpp"
#include "coplan/map_wire.hpp"
#include "coplan/mapper_config.hpp"
#include "coplan/mapper_stage.hpp"
#include "coplan/outage_log.hpp"
#include "coplan/realtime_sched.hpp"
#include "coplan/replica_link.hpp"
#include "coplan/ros2_map.hpp"
#include "coplan/run_recorder.hpp"
#include "coplan/truth_file.hpp"

namespace coplan {
namespace {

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

// The mapper process: receive -> stage -> publish -> record, one step at a time.
class MapperNode {
 public:
  MapperNode(const NodeArgs& a, const std::string& out_dir);
  int Run(bool figures);

 private:
  void AwaitPeers();
  // This step's CenterEstimate and Parameters of every formation; false when asked to stop.
  bool ReceiveFormationInputs(int k);
  // z-bar at each centre before injection: published now (except with the info law, which
  // publishes once the analysis chose the target).
  std::vector<wire::MapProbe> Probe(int k, std::vector<FieldSample>* probes);
  // map.nc of step k (before injection), agent positions from their status of step k.
  void RecordMap(int k, double t);
  std::vector<RawReading> Readings(int k);
  void Advance(int k, std::vector<wire::MapProbe>* probes);
  void WriteRows(int k, double t, const std::vector<FieldSample>& probes, const MapScore& score);
  void Summarize(int interrupted_at);
  int Finish(int interrupted_at, bool figures);

  Node node_;
  const MissionLayout& lo_;
  const int nf_;
  const std::string out_dir_;
  std::unique_ptr<FieldSource> truth_;
  MapperStage mapper_;
  const bool readings_;  // ensemble or source: fed the agents' Measurements
  const bool info_;
  std::unique_ptr<Reader<wire::CenterEstimate>> est_r_;
  std::unique_ptr<Reader<wire::Parameters>> par_r_;
  std::unique_ptr<Reader<wire::AgentStatus>> status_r_;
  std::unique_ptr<Writer<wire::MapProbe>> probe_w_;
  std::unique_ptr<Reader<wire::Measurement>> meas_r_;
  std::unique_ptr<Writer<wire::FieldMap>> map_w_;
  // output.ros2_map_every: the map for ROS 2 tools (ros2_map.hpp), latched.
  std::unique_ptr<Writer<wire::OccupancyGrid>> grid_w_;
  std::unique_ptr<Writer<wire::GridMap>> grid_map_w_;
  void WriteRos2Map(const wire::FieldMap& m);
  bool ros2_map_said_ = false;
  std::unique_ptr<RunRecorder> rec_;  // opened once the peers are there
  std::vector<Eigen::Vector2d> agent_pos_;
  std::map<int, wire::AgentStatus> last_status_;
  std::vector<CenterEstimate> est_;
  std::vector<ThetaVec> theta_;
  std::vector<ThetaMat> cov_, cov_robust_;
  OutageLog outages_;
  std::vector<std::vector<int>> formation_agents_, lost_now_;
  std::vector<double> fusion_refused_, fusion_rejected_,
      fusion_conflicts_;  // the fusions' counts, latest per formation
  long long missing_readings_ = 0, missing_estimates_ = 0, missing_parameters_ = 0, bad_parameters_ = 0;
  long long missing_measurements_ = 0, invalid_measurements_ = 0, invalid_estimates_ = 0;
};

// Real time: a reading late by a scheduling stall is dropped while its agent lives; a lone miss
// is no outage, three in a row are (a stall can make that too: the longest outage is reported).
constexpr int kRealtimeOutageSteps = 3;

MapperNode::MapperNode(const NodeArgs& a, const std::string& out_dir)
    : node_(a, ParticipantName("mapper", 0)),
      lo_(node_.layout()),
      nf_(static_cast<int>(lo_.formations.size())),
      out_dir_(out_dir),
      truth_(MakeFieldSource(node_.scenario(), a.truth_file)),
      mapper_(MapperStageOptionsFor(node_.scenario())),
      readings_(mapper_.takes_readings()),
      info_(PlannerLaw(node_.scenario()) == "info"),
      est_r_(node_.dds().CreateReader<wire::CenterEstimate>()),
      par_r_(node_.dds().CreateReader<wire::Parameters>()),
      status_r_(node_.dds().CreateReader<wire::AgentStatus>()),
      probe_w_(node_.dds().CreateWriter<wire::MapProbe>()),
      meas_r_(readings_ ? node_.dds().CreateReader<wire::Measurement>() : nullptr),
      map_w_(node_.dds().CreateWriter<wire::FieldMap>()),
      agent_pos_(AgentLayout(lo_).size(), Eigen::Vector2d(NAN, NAN)),
      est_(nf_),
      theta_(nf_, ThetaVec::Zero(static_cast<Eigen::Index>(lo_.terms.size()))),
      cov_(nf_, ThetaMat::Identity(static_cast<Eigen::Index>(lo_.terms.size()),
                                   static_cast<Eigen::Index>(lo_.terms.size()))),
      cov_robust_(cov_),
      outages_(node_.realtime() ? kRealtimeOutageSteps : 1),
      formation_agents_(nf_),
      lost_now_(nf_),
      fusion_refused_(nf_, 0),
      fusion_rejected_(nf_, 0),
      fusion_conflicts_(nf_, 0) {
  for (int f = 0; f < nf_; ++f) formation_agents_[f] = AgentsOf(lo_, f);
  if (node_.scenario().output().ros2_map_every() > 0) {
    const std::string& ns = node_.dds().options().ros2_namespace;
    grid_w_ = node_.dds().CreateStdWriter<wire::OccupancyGrid>(wire::Ros2Topic(ns, "coplan/map"), true);
    grid_map_w_ = node_.dds().CreateStdWriter<wire::GridMap>(wire::Ros2Topic(ns, "coplan/grid_map"), true);
  }
}

// The map's frame for ROS 2 tools: the domain's (origin at its corner, x east, y north).
constexpr const char* kRos2MapFrame = "map";

void MapperNode::WriteRos2Map(const wire::FieldMap& m) {
  wire::OccupancyGrid g;
  wire::GridMap gm;
  std::string why;
  if (!wire::ToOccupancyGrid(m, node_.scenario().output().ros2_map_full_scale(), kRos2MapFrame, &g, &why) ||
      !wire::ToGridMap(m, kRos2MapFrame, &gm, &why)) {
    if (!ros2_map_said_) std::cerr << "coplan-mapper: no map for ROS 2 tools (output.ros2_map_every): " << why << "\n";
    ros2_map_said_ = true;
    return;
  }
  grid_w_->Write(g);
  grid_map_w_->Write(gm);
}

void MapperNode::AwaitPeers() {
  const int agents = static_cast<int>(AgentLayout(lo_).size());
  const int est_writers = lo_.consensus ? agents : nf_;  // one fusion per formation, or (consensus) every agent
  std::vector<PeerNeed> needs = {Need("CenterEstimate writers", *est_r_, est_writers),
                                 Need("Parameters writers", *par_r_, est_writers),
                                 Need("AgentStatus writers (the agents)", *status_r_, agents),
                                 Need("MapProbe readers (the planners)", *probe_w_, nf_)};
  if (meas_r_) needs.push_back(Need("Measurement writers (the agents)", *meas_r_, agents));
  node_.AwaitPeers("coplan-mapper", needs);
}

bool MapperNode::ReceiveFormationInputs(int k) {
  auto missing = [&](const char* what, int f, long long* count) {
    ++*count;
    if (StopRequested()) return false;
    if (node_.MissingFormationInputIsFatal())
      throw std::runtime_error(std::string("no ") + what + " of formation " + std::to_string(f) + " for step " +
                               std::to_string(k));
    return true;
  };
  for (int f = 0; f < nf_; ++f) {
    wire::CenterEstimate we;
    if (est_r_->TakeIf(&we, node_.FormationInputWait(k, step_budget::kEstimatesDue, k > 0),
                       [&](const wire::CenterEstimate& x) { return x.formation_id == f && x.step == k; })) {
      if (!FromWire(we, &est_[f])) ++invalid_estimates_;  // the last valid one stands
      fusion_refused_[f] = we.refused_readings;
      fusion_conflicts_[f] = we.conflicting_readings;
      fusion_rejected_[f] = we.rejected_readings;
      lost_now_[f].assign(we.lost_agents.begin(), we.lost_agents.end());
      missing_readings_ += static_cast<long long>(we.lost_agents.size());
      outages_.Observe(k, formation_agents_[f], lost_now_[f]);
    } else if (!missing("CenterEstimate", f, &missing_estimates_)) {
      return false;
    }
    wire::Parameters wp;
    if (par_r_->TakeIf(&wp, node_.FormationInputWait(k, step_budget::kEstimatesDue, k > 0),
                       [&](const wire::Parameters& x) { return x.formation_id == f && x.step == k; })) {
      ThetaVec th;
      ThetaMat c, cr;
      if (static_cast<size_t>(wp.theta.size()) == lo_.terms.size() && FromWire(wp, &th, &c, &cr)) {
        theta_[f] = th;
        cov_[f] = c;
        cov_robust_[f] = cr;
      } else {
        ++bad_parameters_;
      }
    } else if (!missing("Parameters", f, &missing_parameters_)) {
      return false;
    }
  }
  if (StopRequested()) return false;
  est_r_->Discard([&](const wire::CenterEstimate& x) { return x.step <= k; });
  par_r_->Discard([&](const wire::Parameters& x) { return x.step <= k; });
  return true;
}

std::vector<wire::MapProbe> MapperNode::Probe(int k, std::vector<FieldSample>* probes) {
  probes->assign(nf_, FieldSample{});
  std::vector<wire::MapProbe> out(nf_);
  for (int f = 0; f < nf_; ++f) {
    (*probes)[f] = mapper_.Probe(est_[f].center);
    wire::MapProbe& p = out[f];
    p.formation_id = f;
    p.step = k;
    p.stamp_ns = node_.Stamp(k);
    p.x_m = est_[f].center.x();
    p.y_m = est_[f].center.y();
    p.z_bar = (*probes)[f].z;
    p.z_bar_x = (*probes)[f].zx;
    p.z_bar_y = (*probes)[f].zy;
    if (!info_ && f == 0) node_.Mark(k, "probe_out");
    if (!info_) probe_w_->Write(p);
  }
  return out;
}

void MapperNode::RecordMap(int k, double t) {
  wire::AgentStatus st;
  while (status_r_->Take(&st, std::chrono::milliseconds(0))) {
    last_status_[st.agent_id] = st;
    if (st.step == k && st.agent_id >= 0 && st.agent_id < static_cast<int>(agent_pos_.size()))
      agent_pos_[st.agent_id] = Eigen::Vector2d(st.x_m, st.y_m);
  }
  std::vector<Eigen::Vector2d> centers;
  for (int f = 0; f < nf_; ++f) centers.push_back(est_[f].center);
  // theta-hat the map of step k is advanced with (as coplan-sim records it).
  static const std::vector<double> kNone;
  std::vector<double> source;
  if (rec_->SnapshotAt(k)) mapper_.SourceDensity(&source);
  rec_->MapStep(k, t, centers, agent_pos_, mapper_.FuseTheta(theta_, cov_), mapper_.map(), mapper_.truth_grid(),
                rec_->SnapshotAt(k) ? mapper_.map_std() : kNone, source);
  std::fill(agent_pos_.begin(), agent_pos_.end(), Eigen::Vector2d(NAN, NAN));
}

std::vector<RawReading> MapperNode::Readings(int k) {
  if (!readings_) return {};
  std::vector<int> expected;
  for (int f = 0; f < nf_; ++f)
    for (int id : formation_agents_[f])
      if (std::find(lost_now_[f].begin(), lost_now_[f].end(), id) == lost_now_[f].end()) expected.push_back(id);
  return CollectReadings(meas_r_.get(), k, expected,
                         node_.realtime() ? node_.WaitFor(k, step_budget::kEstimatesDue) : node_.agent_timeout(),
                         &missing_measurements_, &invalid_measurements_);
}

void MapperNode::Advance(int k, std::vector<wire::MapProbe>* probes) {
  mapper_.Advance(est_, theta_, cov_, Readings(k));
  if (readings_) {
    const ThetaVec th = mapper_.theta();
    for (int f = 0; f < nf_; ++f) theta_[f] = th;
  }
  for (int f = 0; info_ && f < nf_; ++f) {
    const Eigen::Vector2d target = mapper_.InfoTarget(est_[f].center);
    (*probes)[f].has_target = true;
    (*probes)[f].target_x_m = target.x();
    (*probes)[f].target_y_m = target.y();
    if (f == 0) node_.Mark(k, "probe_out");
    probe_w_->Write((*probes)[f]);
  }
}

void MapperNode::WriteRows(int k, double t, const std::vector<FieldSample>& probes, const MapScore& score) {
  for (int f = 0; f < nf_; ++f) {
    TraceRow r;
    r.step = k;
    r.t_s = t;
    r.formation = f;
    r.center = est_[f].center;
    r.z_hat = est_[f].q_now(0);
    r.z_bar = probes[f].z;
    r.error = r.z_hat - r.z_bar;
    r.rmse = score.rmse;
    r.rmse_rel = score.rmse_rel;
    r.truth_empty = score.empty_truth;
    r.theta.assign(theta_[f].data(), theta_[f].data() + theta_[f].size());
    rec_->Row(r);
  }
}

int MapperNode::Run(bool figures) {
  AwaitPeers();
  rec_ = std::make_unique<RunRecorder>(node_.scenario(), lo_, ObserverOptionsFor(node_.scenario()).grid, out_dir_,
                                       "coplan-mapper", false);
  // SIGTERM / SIGINT (the launcher stopping the run, `docker compose down`; the Node installed
  // the handler): the step under way is abandoned, and the outputs of the steps done are written,
  // the summary saying where the run stopped.
  int interrupted_at = -1;
  const std::string& units = node_.scenario().output().units();
  for (int k = 0; k < lo_.steps && interrupted_at < 0; ++k) {
    if (!node_.ReachStep(k) || !ReceiveFormationInputs(k)) {
      interrupted_at = k;
      break;
    }
    node_.Mark(k, "est_in");
    const double t = k * lo_.ts_s;
    std::vector<FieldSample> probes;
    std::vector<wire::MapProbe> wire_probes = Probe(k, &probes);
    // Scoring against the truth is the simulation's, not the mission's: off the critical path
    // (after the probes the planners wait for), and under runtime.rt_priority below the processes
    // on it until the next step's inputs are awaited.
    const OffCriticalPath background(info_ ? 0 : node_.rt_priority());
    const MapScore score = mapper_.Score(truth_.get(), t);
    RecordMap(k, t);
    Advance(k, &wire_probes);
    WriteRows(k, t, probes, score);
    if (MapDue(k, lo_.steps, node_.scenario().runtime().map_every()))
      map_w_->Write(ToWireMap(mapper_, units, 0, k + 1, node_.Stamp(k + 1)));
    if (grid_w_ && MapDue(k, lo_.steps, node_.scenario().output().ros2_map_every()))
      WriteRos2Map(ToWireMap(mapper_, units, 0, k + 1, node_.Stamp(k + 1)));
    const ThetaVec th = mapper_.theta();
    rec_->Progress(k, std::vector<double>(th.data(), th.data() + th.size()), score.rmse_rel);
  }
  Summarize(interrupted_at);
  return Finish(interrupted_at, figures);
}

void MapperNode::Summarize(int interrupted_at) {
  RunSummary& sum = rec_->summary();
  SetTheta(mapper_.theta(), mapper_.theta_covariance(theta_, cov_, cov_robust_), &sum);
  // Agents' own counters (latest status of each).
  wire::AgentStatus s;
  while (status_r_->Take(&s, std::chrono::milliseconds(0))) last_status_[s.agent_id] = s;
  double missed = 0, agent_rejected = 0;
  for (const auto& kv : last_status_) {
    missed += kv.second.missed_steps;
    agent_rejected += kv.second.rejected_waypoints;
  }
  auto sum_of = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); };
  sum.extra = {{"formations", static_cast<double>(nf_)},
               {"missing_estimates", static_cast<double>(missing_estimates_)},
               {"missing_parameters", static_cast<double>(missing_parameters_)},
               {"bad_parameters", static_cast<double>(bad_parameters_)},
               {"missing_readings", static_cast<double>(missing_readings_)},
               {"agent_missed_waypoints", missed},
               {"lost_agents", static_cast<double>(outages_.outages().size())},
               // Samples refused on reception (inbound.hpp), per topic: the mapper's, and the agents' waypoints.
               {"refused_CenterEstimate", static_cast<double>(est_r_->refused())},
               {"refused_Parameters", static_cast<double>(par_r_->refused())},
               {"refused_AgentStatus", static_cast<double>(status_r_->refused())},
               {"agent_rejected_waypoints", agent_rejected},
               {"fusion_refused_Measurement", sum_of(fusion_refused_)},
               {"fusion_conflicting_readings", sum_of(fusion_conflicts_)},
               // Readings the filter could not use (invalid or non-finite: a robot's stale
               // reading, a sensor fault) or gated out as outliers.
               {"fusion_rejected_readings", sum_of(fusion_rejected_)}};
  if (meas_r_) sum.extra.push_back({"refused_Measurement", static_cast<double>(meas_r_->refused())});
  // The mapper's refusals per reason: refused_<Topic>_<reason> (stale, future, or the field).
  auto per_reason = [&](const char* topic, const std::map<std::string, long long>& reasons) {
    for (const auto& [why, n] : reasons)
      sum.extra.push_back({std::string("refused_") + topic + "_" + why, static_cast<double>(n)});
  };
  per_reason("CenterEstimate", est_r_->refused_reasons());
  per_reason("Parameters", par_r_->refused_reasons());
  per_reason("AgentStatus", status_r_->refused_reasons());
  if (meas_r_) per_reason("Measurement", meas_r_->refused_reasons());
  AppendHoldout(mapper_.holdout(), &sum);
  if (interrupted_at >= 0) sum.extra.push_back({"interrupted_at_step", static_cast<double>(interrupted_at)});
  if (invalid_estimates_ > 0) sum.extra.push_back({"invalid_estimates", static_cast<double>(invalid_estimates_)});
  if (readings_) {
    AppendEstimatorStatus(mapper_, &sum);
    sum.extra.push_back({"missing_measurements", static_cast<double>(missing_measurements_)});
    sum.extra.push_back({"invalid_measurements", static_cast<double>(invalid_measurements_)});
  }
  for (const auto& kv : outages_.outages()) {
    const std::string id = "lost_agent_" + std::to_string(kv.first);
    sum.extra.push_back({id + "_from_step", static_cast<double>(kv.second.from_step)});
    if (kv.second.back_step >= 0) sum.extra.push_back({id + "_back_at_step", static_cast<double>(kv.second.back_step)});
    sum.extra.push_back({id + "_outages", static_cast<double>(kv.second.outages)});
  }
}

int MapperNode::Finish(int interrupted_at, bool figures) {
  rec_->Close();
  if (interrupted_at >= 0) {  // no acknowledgements awaited, no figures: the launcher's grace is short
    std::cerr << "coplan-mapper: interrupted at step " << interrupted_at << "; wrote " << out_dir_
              << "/trace.csv, summary.json and map.nc of the steps before it\n";
    return kExitRuntime;
  }
  probe_w_->WaitForAcks(std::chrono::seconds(2));
  map_w_->WaitForAcks(std::chrono::seconds(2));
  return rec_->Report(figures);
}

// The replicated ensemble's recorder: a replica of its own (never the reference, publishing no
// digest) that reads every agent's readings from the mission's start, and writes the run's
// outputs (and FieldMap, map_id 0). The mission does not need it: killed, the agents go on.
int RunReplicaRecorder(const NodeArgs& a, const std::string& out_dir, bool figures) {
  Node node(a, ParticipantName("mapper", 0));
  const std::unique_ptr<FieldSource> truth = MakeFieldSource(node.scenario(), a.truth_file);
  ReplicaLink replica(node, ReplicaLink::kRecorder, out_dir, truth.get());
  node.AwaitPeers("coplan-mapper (recorder)", replica.Needs(static_cast<int>(AgentLayout(node.layout()).size())));
  int interrupted_at = -1;
  for (int k = 0; k < node.steps(); ++k) {
    if (!node.ReachStep(k)) {
      interrupted_at = k;
      break;
    }
    replica.Observe(k);
  }
  const int status = replica.Finish("", figures && interrupted_at < 0);
  if (interrupted_at < 0) return status;
  std::cerr << "coplan-mapper (recorder): interrupted at step " << interrupted_at << "; wrote " << out_dir
            << "/trace.csv, summary.json and map.nc of the steps before it\n";
  return kExitRuntime;
}

}  // namespace

int RunMapper(const NodeArgs& a, const std::string& out_dir, bool no_figures) {
  if (ToMissionLayout(LoadMissionScenario(a.config, a.overrides)).replicated)
    return RunReplicaRecorder(a, out_dir, !no_figures);
  MapperNode node(a, out_dir);
  return node.Run(!no_figures);
}

}  // namespace coplan
