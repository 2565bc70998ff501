// coplan-fusion: the cooperative KF + RLS of one formation over DDS.
#include "fusion_node.hpp"

#include <cmath>
#include <iostream>
#include <limits>
#include <map>

#include "coplan/formation_fusion.hpp"
#include "coplan/fusion_config.hpp"
#include "coplan/fusion_wire.hpp"
#include "coplan/peer_watch.hpp"

namespace coplan {

namespace {

// One formation's cooperative KF + RLS: collect the readings -> filter -> publish.
class FusionNode {
 public:
  FusionNode(const NodeArgs& a, int formation);
  int Run();

 private:
  void AwaitPeers();
  // A lost agent announcing that it rejoins (AgentStatus.health = rejoining) is waited for again.
  void HearRejoining();
  // How long to wait for the next reading of step k: lockstep waits for every live agent (an
  // agent not yet heard from may still be starting: the step timeout; a heard one: the agent
  // timeout; lost ones only briefly); real time waits until the phase deadline.
  std::chrono::milliseconds ReadingWait(int k) const;
  // The readings of step k into pos_, val_, have_.
  void Collect(int k);
  // Late and second readings after step k's collection; returns the agents missing at step k.
  std::vector<int32_t> Settle(int k);
  void Publish(int k, const std::vector<int32_t>& lost_now);
  int SlotOf(int agent) const;
  // A second reading of (agent, step) that differs from the first is a conflict: counted, said on
  // the 1st, 10th, 100th... (a burst is another writer in the agents' partitions: without DDS
  // Security anyone may write there). Returns whether it differs.
  bool CountConflict(const wire::Measurement& m, const Eigen::Vector2d& p, double v);

  Node node_;
  const MissionLayout& lo_;
  const int formation_;
  const std::vector<int> ids_;
  const std::vector<std::string> terms_;
  FormationFusion fusion_;
  std::unique_ptr<Reader<wire::Measurement>> meas_;
  std::unique_ptr<Reader<wire::AgentStatus>> status_;
  std::unique_ptr<Writer<wire::CenterEstimate>> est_w_;
  std::unique_ptr<Writer<wire::Parameters>> par_w_;
  std::vector<Eigen::Vector2d> pos_;
  std::vector<double> val_;
  std::vector<double> pos_std_;      // each reading's position std (a robot's pose; 0: exact), m
  bool said_robots_ = false;         // the paper's identifier on robots: said once
  std::vector<bool> have_, voided_;  // voided: two different readings came for the slot
  PeerWatch watch_;                  // the formation's agents, by slot (lockstep: lost ones are not waited for again)
  long long late_ = 0;
  long long conflicts_ = 0;  // second readings of an (agent, step) that differ from the first
  // The readings taken at the last steps, to tell a late second reading from a repeat.
  static constexpr int kConflictSteps = 8;
  // Conflicts from which the run says that another writer is at work (one may be a restarted
  // agent's repeat of a step with a new reading; ten are not).
  static constexpr long long kConflictBurst = 10;
  struct Taken {
    std::vector<Eigen::Vector2d> pos;
    std::vector<double> val;
    std::vector<bool> have;
  };
  std::map<int, Taken> taken_;
  bool identifiable_ = true;  // the filter's verdict at the last step (logged when it changes)
};

int CheckedFormation(const MissionLayout& lo, int formation) {
  CheckFormation(lo, formation);
  return formation;
}

FusionNode::FusionNode(const NodeArgs& a, int formation)
    : node_(a, ParticipantName("fusion", formation), -1, formation),
      lo_(node_.layout()),
      formation_(CheckedFormation(lo_, formation)),
      ids_(AgentsOf(lo_, formation)),
      terms_(TermList(node_.scenario())),
      fusion_(KfOptionsFor(node_.scenario()), lo_.terms, RlsOptionsFor(node_.scenario()),
              lo_.formations[static_cast<size_t>(formation_)].spin_rad_per_step),
      // The formation's agents' readings and statuses only (their partitions, qos.hpp).
      meas_(node_.dds().CreateReader<wire::Measurement>(nullptr, AgentPartitionsOf(ids_))),
      status_(node_.dds().CreateReader<wire::AgentStatus>(nullptr, AgentPartitionsOf(ids_))),
      est_w_(node_.dds().CreateWriter<wire::CenterEstimate>()),
      par_w_(node_.dds().CreateWriter<wire::Parameters>()),
      pos_(ids_.size()),
      val_(ids_.size()),
      pos_std_(ids_.size()),
      have_(ids_.size()),
      voided_(ids_.size()),
      watch_(static_cast<int>(ids_.size())) {}

void FusionNode::AwaitPeers() {
  const int agents = static_cast<int>(ids_.size()), formations = static_cast<int>(lo_.formations.size());
  node_.AwaitPeers("coplan-fusion " + std::to_string(formation_),
                   {Need("Measurement writers (the agents)", *meas_, agents),
                    Need("AgentStatus writers (the agents)", *status_, agents),
                    Need("CenterEstimate readers (the mapper and planners)", *est_w_, 1 + formations),
                    Need("Parameters readers (the mapper)", *par_w_, 1)});
}

int FusionNode::SlotOf(int agent) const {
  for (size_t i = 0; i < ids_.size(); ++i)
    if (ids_[i] == agent) return static_cast<int>(i);
  return -1;
}

bool FusionNode::CountConflict(const wire::Measurement& m, const Eigen::Vector2d& p, double v) {
  const bool same = m.x_m == p.x() && m.y_m == p.y() && (m.valid ? m.value == v : std::isnan(v));
  if (!same && IsPowerOfTen(++conflicts_))
    std::cerr << "coplan-fusion " << formation_ << ": agent " << m.agent_id << " step " << m.step
              << ": a second, different reading (" << conflicts_
              << " so far; one that comes while its step is collected voids both, a later one is counted)"
              << (conflicts_ >= kConflictBurst ? ": a burst, another writer writes this mission's readings (DDS "
                                                 "Security grants each agent its own: make-pki.sh)"
                                               : "")
              << "\n";
  return !same;
}

void FusionNode::HearRejoining() {
  wire::AgentStatus st;
  while (status_->Take(&st, std::chrono::milliseconds(0)))
    if (st.formation_id == formation_ && st.health == wire::kHealthRejoining && SlotOf(st.agent_id) >= 0 &&
        watch_.Rejoining(SlotOf(st.agent_id)))
      std::cerr << "coplan-fusion " << formation_ << ": agent " << st.agent_id << " is rejoining\n";
}

std::chrono::milliseconds FusionNode::ReadingWait(int k) const {
  if (node_.realtime()) return node_.WaitFor(k, step_budget::kReadingsDue);
  std::vector<int> missing;
  for (size_t i = 0; i < ids_.size(); ++i)
    if (!have_[i]) missing.push_back(static_cast<int>(i));
  // Step 1's readings follow the first waypoint: they wait for the whole mission's start-up.
  if (k == 1)
    return watch_.WaitAny(missing, node_.FirstLoopWait(node_.WaitFor(k, 0)),
                          node_.FirstLoopWait(node_.agent_timeout()));
  return watch_.WaitAny(missing, node_.WaitFor(k, 0), node_.agent_timeout());
}

void FusionNode::Collect(int k) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::fill(pos_.begin(), pos_.end(), Eigen::Vector2d(nan, nan));
  std::fill(val_.begin(), val_.end(), nan);
  std::fill(pos_std_.begin(), pos_std_.end(), 0.0);
  std::fill(have_.begin(), have_.end(), false);
  std::fill(voided_.begin(), voided_.end(), false);
  auto want = [&](const wire::Measurement& m) { return m.formation_id == formation_ && m.step == k; };
  for (size_t got = 0; got < ids_.size();) {
    wire::Measurement m;
    if (!meas_->TakeIf(&m, ReadingWait(k), want)) break;
    const int i = SlotOf(m.agent_id);
    if (i < 0) continue;
    if (have_[i]) {
      // Neither copy is used: which one is the agent's cannot be told (without security).
      if (!voided_[i] && CountConflict(m, pos_[i], val_[i])) voided_[i] = true;
      continue;
    }
    have_[i] = true;
    ++got;
    if (watch_.Heard(i) == PeerWatch::Change::kBack)
      std::cerr << "coplan-fusion " << formation_ << ": agent " << m.agent_id << " is back (step " << m.step << ")\n";
    pos_[i] = Eigen::Vector2d(m.x_m, m.y_m);
    pos_std_[i] = m.pos_std_m;
    if (m.pos_std_m > 0 && !said_robots_ && lo_.estimator == EstimatorKind::kPaper) {
      said_robots_ = true;  // measured on coplan-robot-sim: docs/BENCHMARKS.md, "Robots in the loop"
      std::cerr
          << "coplan-fusion " << formation_ << ": warning: agent " << m.agent_id
          << " is on a robot (its pose has a std of " << m.pos_std_m
          << " m): the paper's identifier takes the steps where the formation held still, which robots seldom "
             "do, and a robot run's path is a draw its D-hat follows: on simulated robots it came out 20 % low to 4 % "
             "high on one seed (up to 40 % off with K30 readings). "
             "estimator.kind=ensemble matched the "
             "simulated agents within 2 % (docs/BENCHMARKS.md, \"Robots in the loop\")\n";
    }
    if (m.valid) val_[i] = m.value;
  }
  for (size_t i = 0; i < ids_.size(); ++i)
    if (voided_[i]) val_[i] = nan;  // the slot's reading is invalid: the filter counts it as rejected
}

std::vector<int32_t> FusionNode::Settle(int k) {
  meas_->Discard([&](const wire::Measurement& m) { return m.formation_id != formation_; });
  // A lost agent that speaks again (a restarted agent rejoining) is waited for from now on.
  meas_->ForEach([&](const wire::Measurement& m) {
    const int i = SlotOf(m.agent_id);
    if (i >= 0 && watch_.Rejoining(i))
      std::cerr << "coplan-fusion " << formation_ << ": agent " << m.agent_id << " is back (step " << m.step << ")\n";
  });
  // Second readings still queued of this step or of the last kConflictSteps (they came after
  // the step had all it waited for): compared with the readings taken.
  taken_[k] = {pos_, val_, have_};
  while (!taken_.empty() && taken_.begin()->first < k - kConflictSteps) taken_.erase(taken_.begin());
  meas_->ForEach([&](const wire::Measurement& m) {
    const auto t = taken_.find(m.step);
    const int i = t == taken_.end() ? -1 : SlotOf(m.agent_id);
    if (i >= 0 && t->second.have[i]) CountConflict(m, t->second.pos[i], t->second.val[i]);
  });
  late_ += static_cast<long long>(meas_->Discard([&](const wire::Measurement& m) { return m.step <= k; }));
  std::vector<int32_t> lost_now;
  for (size_t i = 0; i < ids_.size(); ++i) {
    if (have_[i]) continue;
    lost_now.push_back(ids_[i]);
    if (!node_.realtime() && watch_.Silent(static_cast<int>(i)) == PeerWatch::Change::kLost)
      std::cerr << "coplan-fusion " << formation_ << ": agent " << ids_[i] << " silent at step " << k
                << ", going on without it\n";
  }
  return lost_now;
}

void FusionNode::Publish(int k, const std::vector<int32_t>& lost_now) {
  const KfStatus& ks = fusion_.kf().status();
  wire::CenterEstimate we = ToWire(fusion_.estimate(), formation_, k, node_.Stamp(k),
                                   static_cast<uint32_t>(ks.rejected_gate + ks.rejected_nonfinite), lost_now);
  we.refused_readings = static_cast<uint32_t>(meas_->refused());
  we.conflicting_readings = static_cast<uint32_t>(conflicts_);
  node_.Mark(k, "est_out");
  if (!est_w_->Write(we))
    std::cerr << "coplan-fusion " << formation_ << ": CenterEstimate write failed at step " << k << "\n";
  if (!par_w_->Write(ToWire(fusion_.rls(), terms_, formation_, k, node_.Stamp(k))))
    std::cerr << "coplan-fusion " << formation_ << ": Parameters write failed at step " << k << "\n";
}

int FusionNode::Run() {
  AwaitPeers();
  for (int k = 0; k < lo_.steps; ++k) {
    node_.AtStep(k);
    HearRejoining();
    Collect(k);
    node_.Mark(k, "meas_in");
    const std::vector<int32_t> lost_now = Settle(k);
    fusion_.Step(pos_, val_, pos_std_);  // exact positions (simulated agents): as coplan-sim's step
    ReportIdentifiability("coplan-fusion " + std::to_string(formation_), fusion_.kf(), k, &identifiable_);
    if (fusion_.kf().initialized()) Publish(k, lost_now);  // else no reading yet (real time): nothing for step k
  }
  est_w_->WaitForAcks(std::chrono::seconds(2));
  par_w_->WaitForAcks(std::chrono::seconds(2));
  if (late_ > 0) std::cerr << "coplan-fusion " << formation_ << ": " << late_ << " late measurement(s) dropped\n";
  return kExitOk;
}

}  // namespace

int RunFusion(const NodeArgs& a, int formation) {
  FusionNode fusion(a, formation);
  return fusion.Run();
}

}  // namespace coplan
