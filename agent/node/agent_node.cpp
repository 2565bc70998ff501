// coplan-agent: one robot. Its sensor: simulated, sampling the scenario's truth field (same seed
// -> same readings as coplan-sim), a SenseAir K30 on a serial port (agent.sensor = k30), or the
// robot's own driver (topic); its motion: single-integrator toward the latest waypoint, or the
// robot's, which it hears from the robot's localisation and drives with goals (robot_link.hpp).
#include "agent_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>

#include <nlohmann/json.hpp>

#include "coplan/agent_config.hpp"
#include "coplan/k30_port.hpp"
#include "coplan/node.hpp"
#include "coplan/peer_watch.hpp"
#include "coplan/percentile.hpp"
#include "coplan/replica_link.hpp"
#include "coplan/sensor.hpp"
#include "coplan/truth_file.hpp"

#include "consensus_link.hpp"
#include "robot_link.hpp"

namespace coplan {

namespace {

// One robot: measure -> publish -> await the waypoint -> move, one step at a time.
class AgentNode {
 public:
  AgentNode(const NodeArgs& a, int id);
  int Run(bool rejoin, const AgentOutputs& out);

 private:
  // A restarted agent takes up from the latest waypoint addressed to it: the step to start at.
  int Rejoin();
  // The same, replicated: from the reference's history of readings, replayed (ReplicaLink::Rejoin).
  int RejoinReplica();
  void AwaitPeers();
  // This agent fell behind the mission (stopped, SIGSTOP/SIGCONT, or starved of CPU): it skips
  // from step `next` to step `to`, taking the noise draws of the steps it missed (one per step,
  // so the stream stays aligned), and says it is rejoining.
  void CatchUp(int next, int to);
  // Reads at step k, publishes the Measurement and the AgentStatus; feeds the consensus share.
  // Returns the Measurement as written.
  wire::Measurement Measure(int k);
  // The waypoint of k+1 (or a newer one); moves target_. Returns the step the agent is at then
  // (k, or later when it caught up).
  int AwaitWaypoint(int k);
  void WriteLatency(const std::string& path);  // Percentile sorts the samples
  // Whether the readings are the simulated sensor's (its noise stream to keep aligned, its truth
  // to simulate ahead); not with a K30 or a robot's own sensor.
  bool SimulatedReadings() const { return !k30_ && (!robot_ || robot_->simulated_sensor()); }
  bool Mine(const wire::Waypoint& x) const { return x.agent_id == id_ && InsideDomain(x.x_m, x.y_m, lx_, ly_); }
  // Lockstep: a waypoint of a step beyond `next` makes the agent skip ahead only on the mission's
  // evidence (the other agents' statuses at its step before), never on a waypoint alone (four
  // rogue waypoints for step 570): until then it stays queued, not followed. Realtime: the clock.
  bool Evidenced(int step, int next) const {
    return node_.realtime() || step <= next || step <= node_.MissionEvidence() + 1;
  }

  Node node_;
  const MissionLayout& lo_;
  const SensorOptions sensor_options_;
  const int id_;
  const AgentRef me_;
  std::unique_ptr<FieldSource> truth_;
  SimulatedSensor sensor_;
  std::unique_ptr<K30Port>
      k30_;  // agent.sensor = k30 in lockstep: the real sensor instead of sensor_, read in the step
  std::unique_ptr<RobotLink>
      robot_;  // the robot's seams (real time: topic sensor, pose, motion; the K30 in its thread)
  Eigen::Vector2d pos_, target_;
  const double lx_, ly_;
  std::unique_ptr<Writer<wire::Measurement>> meas_;
  std::unique_ptr<Writer<wire::AgentStatus>> status_;
  std::unique_ptr<Reader<wire::Waypoint>> wps_;
  std::unique_ptr<ConsensusLink> consensus_;
  std::unique_ptr<ReplicaLink> replica_;  // the replicated ensemble: this agent's replica, its planner
  wire::AgentStatus st_;
  PeerWatch planner_{1};  // the formation's planner (consensus: lost after its timeouts, then planned for locally)
  long long rejected_waypoints_ = 0;
  std::chrono::steady_clock::time_point written_;  // when the last Measurement was written
  std::vector<double> latency_ms_;
};

// A reading of the K30 (ppm), NaN when the exchange failed (counted by the port).
double ReadK30(K30Port* port) {
  uint16_t ppm = 0;
  return port->Read(&ppm) ? static_cast<double>(ppm) : std::numeric_limits<double>::quiet_NaN();
}

std::unique_ptr<K30Port> OpenK30(const config::Scenario& s) {
  if (s.agent().sensor() != "k30") return nullptr;
  return std::make_unique<K30Port>(
      s.agent().k30().device(), std::chrono::milliseconds(static_cast<long long>(1000 * s.agent().k30().timeout_s())));
}

void PrintK30Counts(int id, const K30Port& port) {
  std::cerr << "coplan-agent " + std::to_string(id) + ": " + K30Port::Describe(port.counts()) + "\n";
}

AgentNode::AgentNode(const NodeArgs& a, int id)
    : node_(a, ParticipantName("agent", id), id, Node::kSendersFormation),
      lo_(node_.layout()),
      sensor_options_(SensorOptionsFor(node_.scenario())),
      id_(id),
      me_(AgentSlot(lo_, id)),
      truth_(MakeFieldSource(node_.scenario(), a.truth_file)),
      sensor_(truth_.get(), sensor_options_, AgentSeed(lo_.seed, me_.formation, me_.slot)),
      k30_(node_.realtime() ? nullptr : OpenK30(node_.scenario())),
      robot_(RobotLink::Open(node_, id)),
      pos_(InitialPositions(lo_.formations[me_.formation])[me_.slot]),
      target_(pos_),
      lx_(node_.scenario().domain().lx_m()),
      ly_(node_.scenario().domain().ly_m()),
      meas_(node_.dds().CreateWriter<wire::Measurement>()),
      status_(node_.dds().CreateWriter<wire::AgentStatus>()),
      wps_(
          node_.dds().CreateReader<wire::Waypoint>(nullptr, {FormationPartition(me_.formation)})) {  // its planner only
  // A refused waypoint counts once per formation: by the agent it names, or by the formation's
  // first agent when it names none of the formation's (every agent of it reads it).
  const std::vector<int> mates = AgentsOf(lo_, me_.formation);
  wps_->CountRefusedFor([id, mates](const wire::Waypoint& w) {
    return w.agent_id == id ||
           (id == mates.front() && std::find(mates.begin(), mates.end(), w.agent_id) == mates.end());
  });
  node_.SetSelfAgent(id);
  st_.agent_id = id;
  st_.formation_id = me_.formation;
  st_.speed_limit_m_s = lo_.agent_speed_m_s;
  latency_ms_.reserve(static_cast<size_t>(lo_.steps));
}

int AgentNode::Rejoin() {
  // Catching up until no newer waypoint is queued (sampling a simulated truth up to the current
  // step takes time while the mission goes on). Only a waypoint it can use: inside the domain,
  // and of a step of this mission (a NaN position crashed the agent, a step beyond the mission
  // made it replay noise draws for ever).
  auto mine = [&](const wire::Waypoint& x) {
    return Mine(x) && x.step >= 0 && x.step < lo_.steps && Evidenced(x.step, 0);
  };
  st_.health = wire::kHealthRejoining;  // tells the fusion to wait for this agent again
  status_->Write(st_);
  wire::Waypoint w;
  if (!wps_->TakeIf(&w, node_.agent_timeout(), mine))
    throw std::runtime_error("rejoin: no waypoint for agent " + std::to_string(id_) + " arrived");
  int k0 = 0, replayed = 0;
  for (;;) {
    while (wps_->TakeIf(&w, std::chrono::milliseconds(0), mine)) {}  // the newest queued
    const int target_step = node_.realtime() ? std::max(w.step, node_.NextStep()) : w.step;
    if (target_step <= k0 && replayed > 0) break;
    k0 = target_step;
    pos_ = Eigen::Vector2d(w.x_m, w.y_m);
    // One noise draw per step: replay the draws of the steps missed, so the stream stays aligned.
    for (; replayed < k0; ++replayed)
      if (SimulatedReadings()) sensor_.Measure(pos_.x(), pos_.y(), replayed * lo_.ts_s);
  }
  std::cerr << "coplan-agent " << id_ << ": rejoined at step " << k0 << "\n";
  st_.health = wire::kHealthOk;
  target_ = pos_;
  return k0;
}

int AgentNode::RejoinReplica() {
  st_.health = wire::kHealthRejoining;
  status_->Write(st_);
  const int k0 = replica_->Rejoin(node_.FirstLoopWait(node_.agent_timeout()), &pos_);
  // One noise draw per step: the draws of the steps missed, so the stream stays aligned.
  for (int j = 0; j < k0 && SimulatedReadings(); ++j) sensor_.Measure(pos_.x(), pos_.y(), j * lo_.ts_s);
  std::cerr << "coplan-agent " << id_ << ": rejoined at step " << k0 << " from its last position (" << pos_.x() << ", "
            << pos_.y() << ")\n";
  st_.health = wire::kHealthOk;
  target_ = pos_;
  return k0;
}

void AgentNode::AwaitPeers() {
  // Readers of its readings and status: its formation's fusion (central; it reads its formation's
  // agents' partitions only) and the mapper (status; readings when its estimator is fed them);
  // its waypoints' writer: the formation's planner. Replicated: the other agents read its
  // readings, and it plans for itself.
  const int fusions = lo_.consensus ? 0 : 1;
  const bool mapper_reads = lo_.estimator != EstimatorKind::kPaper;
  const int agents = static_cast<int>(AgentLayout(lo_).size());
  std::vector<PeerNeed> needs;
  if (replica_) {
    needs = replica_->Needs(agents);
    needs.push_back(Need("Measurement readers (the other agents)", *meas_, agents - 1));
  } else {
    needs = {Need("Waypoint writers (the planner)", *wps_, 1),
             Need("AgentStatus readers (fusion, mapper)", *status_, fusions + 1),
             Need("Measurement readers (fusion, mapper)", *meas_, fusions + (mapper_reads ? 1 : 0))};
  }
  if (consensus_)
    for (auto& n : consensus_->Needs()) needs.push_back(std::move(n));
  if (robot_)
    for (auto& n : robot_->Needs()) needs.push_back(std::move(n));
  node_.AwaitPeers("coplan-agent " + std::to_string(id_), needs);
}

void AgentNode::CatchUp(int next, int to) {
  std::cerr << "coplan-agent " << id_ << ": fell behind at step " << next << "; rejoining at step " << to << "\n";
  if (SimulatedReadings())
    for (int j = next; j < to; ++j) sensor_.Measure(pos_.x(), pos_.y(), j * lo_.ts_s);
  if (replica_)
    for (int j = next; j < to; ++j) replica_->Skip(j);
  st_.health = wire::kHealthRejoining;  // tells the fusion to wait for this agent again
  st_.step = to;
  status_->Write(st_);
  st_.health = wire::kHealthOk;
}

wire::Measurement AgentNode::Measure(int k) {
  wire::Measurement m;
  m.agent_id = id_;
  m.formation_id = me_.formation;
  m.step = k;
  m.stamp_ns = node_.Stamp(k);
  if (robot_) {
    const RobotLink::Sample r = robot_->At(
        k, [&](const Eigen::Vector2d& p) { return sensor_.Measure(p.x(), p.y(), k * lo_.ts_s); }, pos_);
    if (robot_->pose_from_robot()) pos_ = r.pos, m.pos_std_m = r.pos_std_m;
    m.stamp_ns = r.stamp_ns;
    m.value = r.value;
  } else {
    m.value = k30_ ? ReadK30(k30_.get()) : sensor_.Measure(pos_.x(), pos_.y(), k * lo_.ts_s);
  }
  m.x_m = pos_.x();
  m.y_m = pos_.y();
  m.noise_std = sensor_options_.noise_std;
  m.valid = std::isfinite(m.value);
  written_ = std::chrono::steady_clock::now();
  node_.Mark(k, "meas_out");
  meas_->Write(m);
  if (consensus_) consensus_->Step(k, pos_, m.valid ? m.value : NAN);
  st_.step = k;
  st_.stamp_ns = m.stamp_ns;
  // Outside the domain + refused on reception, each refused sample counted by one agent of the
  // formation (CountRefusedFor in the constructor).
  st_.rejected_waypoints = static_cast<uint32_t>(rejected_waypoints_ + wps_->refused_mine());
  st_.x_m = pos_.x();
  st_.y_m = pos_.y();
  status_->Write(st_);
  return m;
}

int AgentNode::AwaitWaypoint(int k) {
  // The waypoint of k+1, or a newer one (this agent fell behind: the mission went on); never
  // one outside the domain (InsideDomain is false for a NaN too): it is dropped and counted,
  // so it neither moves the agent nor stands in for the planner's (nor makes it skip ahead).
  wps_->Discard([&](const wire::Waypoint& x) {
    if (x.agent_id != id_ || InsideDomain(x.x_m, x.y_m, lx_, ly_)) return false;
    if (IsPowerOfTen(++rejected_waypoints_))
      std::cerr << "coplan-agent " << id_ << ": a waypoint for step " << x.step << " at (" << x.x_m << ", " << x.y_m
                << ") is outside the domain [0, " << lx_ << "] x [0, " << ly_ << "]: not followed; "
                << rejected_waypoints_ << " so far\n";
    return true;
  });
  auto mine = [&](const wire::Waypoint& x) { return Mine(x) && x.step >= k + 1 && Evidenced(x.step, k + 1); };
  // The first waypoint (step 1's) comes once every process is past its start-up wait.
  const auto wait = node_.realtime() ? node_.WaitFor(k, step_budget::kWaypointDue)
                    : k == 0         ? node_.FirstLoopWait(node_.WaitFor(k, 0))
                                     : node_.WaitFor(k, 0);
  // Consensus: once the planner has been heard, it gets step_budget::kPlannerTimeouts agent
  // timeouts; then the agent plans for itself (its shadow of the planner).
  const auto heard_wait =
      consensus_ && !node_.realtime() ? step_budget::kPlannerTimeouts * node_.agent_timeout() : wait;
  wire::Waypoint w;
  const bool got_wp = wps_->TakeIf(&w, planner_.Wait(0, wait, heard_wait), mine);
  const Eigen::Vector2d shadow = consensus_ ? consensus_->ShadowWaypoint(k) : Eigen::Vector2d::Zero();
  if (got_wp && !node_.realtime()) {
    while (wps_->TakeIf(&w, std::chrono::milliseconds(0), mine)) {}  // the newest queued
    if (w.step > k + 1) {
      CatchUp(k + 1, w.step);
      k = w.step - 1;  // the move is this waypoint's; the next reading is of its step
    }
  }
  if (got_wp) {
    node_.Mark(k, "wp_in");
    if (planner_.Heard(0) == PeerWatch::Change::kBack)
      std::cerr << "coplan-agent " << id_ << ": planner back at step " << k << "\n";
    latency_ms_.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - written_).count());
    target_ = Eigen::Vector2d(w.x_m, w.y_m);
  } else if (consensus_ && planner_.heard(0)) {
    if (planner_.Silent(0) == PeerWatch::Change::kLost)
      std::cerr << "coplan-agent " << id_ << ": planner silent at step " << k << ", planning locally\n";
    target_ = shadow;
    ++st_.missed_steps;
  } else {
    ++st_.missed_steps;
    if (!node_.realtime())
      throw std::runtime_error("no waypoint for step " + std::to_string(k + 1) + " within runtime.step_timeout_s");
  }
  // Drop waypoints of steps already past (others' or stale ones).
  wps_->Discard([&](const wire::Waypoint& x) { return x.agent_id != id_ || x.step <= k + 1; });
  return k;
}

void AgentNode::WriteLatency(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("--latency-out " + path + ": cannot write");
  const size_t n = latency_ms_.size();
  const double p50 = Percentile(latency_ms_, 50), p99 = Percentile(latency_ms_, 99), mx = Percentile(latency_ms_, 100);
  const nlohmann::ordered_json j = {{"agent_id", id_}, {"mode", node_.realtime() ? "realtime" : "lockstep"},
                                    {"samples", n},    {"p50_ms", p50},
                                    {"p99_ms", p99},   {"max_ms", mx}};
  f << j.dump() << "\n";
}

int AgentNode::Run(bool rejoin, const AgentOutputs& out) {
  if (lo_.consensus && rejoin && !node_.realtime())
    throw InputError(
        "--rejoin: not supported in lockstep consensus mode (a share cannot catch up its neighbours' history)");
  if (lo_.replicated && rejoin && !node_.realtime())
    throw InputError(
        "--rejoin: a replicated agent takes up a running mission in real time only (in lockstep the "
        "others do not wait for it)");
  if (lo_.replicated) replica_ = std::make_unique<ReplicaLink>(node_, id_, out.replica_dir, truth_.get());
  const int k0 = !rejoin ? 0 : replica_ ? RejoinReplica() : Rejoin();
  if (lo_.consensus) {
    consensus_ = std::make_unique<ConsensusLink>(node_, id_, me_);
    if (rejoin) consensus_->Rejoined(k0);
  }
  AwaitPeers();
  for (int k = k0; k < lo_.steps; ++k) {
    if (node_.realtime()) {
      const int now = node_.NextStep() - 1;  // the step under way
      if (now > k + 1 && now < lo_.steps) {
        CatchUp(k, now);
        k = now;
      }
      node_.SleepUntil(k, 0.0);
    }
    node_.AtStep(k);
    const wire::Measurement m = Measure(k);
    if (replica_) {
      // Its replica scores the map against the truth of step k: the next one is prepared after.
      target_ = replica_->Step(k, m);
      if (SimulatedReadings()) truth_->Prepare((k + 1) * lo_.ts_s);
    } else {
      // The truth of the next step is simulated now, while the waypoint is awaited, not after the
      // tick (in real time that cost would fall inside the fusion's deadline).
      if (SimulatedReadings()) truth_->Prepare((k + 1) * lo_.ts_s);
      k = AwaitWaypoint(k);
    }
    if (robot_ && robot_->moves_robot())
      robot_->Goal(k + 1, target_, lo_.agent_speed_m_s);  // the robot moves; its pose says where to
    else pos_ = MoveToward(pos_, target_, lo_.agent_speed_m_s, lo_.ts_s);
  }
  if (k30_) PrintK30Counts(id_, *k30_);
  if (robot_) {
    robot_->Stop();  // ros2_twist: the robot stands still once the mission is over
    robot_->PrintCounts();
  }
  if (!out.latency.empty()) WriteLatency(out.latency);
  if (consensus_ && !out.share.empty()) consensus_->WriteSummary(out.share);
  st_.health = wire::kHealthOk;
  status_->Write(st_);
  meas_->WaitForAcks(std::chrono::seconds(2));
  status_->WaitForAcks(std::chrono::seconds(2));
  return replica_ ? replica_->Finish(out.share, out.figures) : kExitOk;
}

}  // namespace

int ProbeAgentSensor(const NodeArgs& a, int id, int readings) {
  const config::Scenario sc = LoadMissionScenario(a.config, a.overrides);
  ValidateAgentKeys(sc);
  AgentSlot(ToMissionLayout(sc), id);
  if (sc.agent().sensor() != "k30")
    throw InputError("--probe-sensor: agent.sensor is '" + sc.agent().sensor() + "', not a device to probe (k30)");
  const std::unique_ptr<K30Port> port = OpenK30(sc);
  int valid = 0;
  for (int i = 1; i <= readings; ++i) {
    const K30Port::Counts before = port->counts();
    const double v = ReadK30(port.get());
    const K30Port::Counts& after = port->counts();
    std::cout << "reading " << i << ": ";
    if (std::isfinite(v)) std::cout << v << " ppm\n";
    else if (after.crc_errors > before.crc_errors) std::cout << "none (a corrupted reply)\n";
    else if (after.disconnects > before.disconnects || after.reopen_failures > before.reopen_failures)
      std::cout << "none (the device is gone)\n";
    else std::cout << "none (no reply within agent.k30.timeout_s)\n";
    valid += std::isfinite(v) ? 1 : 0;
  }
  PrintK30Counts(id, *port);
  if (valid == 0) throw std::runtime_error("no reading from the K30 on " + sc.agent().k30().device());
  return kExitOk;
}

int RunAgent(const NodeArgs& a, int id, bool rejoin, const AgentOutputs& out) {
  AgentNode agent(a, id);
  return agent.Run(rejoin, out);
}

}  // namespace coplan
