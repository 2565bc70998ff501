// coplan-planner: motion law and formation control of one formation over DDS.
#include "planner_node.hpp"

#include <cmath>

#include "coplan/formation_planner.hpp"
#include "coplan/fusion_wire.hpp"
#include "coplan/peer_watch.hpp"
#include "coplan/planner_config.hpp"

namespace coplan {
namespace {

// The formation's waypoints of step `step`, one per agent (slot order).
void PublishWaypoints(const Node& node, int formation, const std::vector<int>& ids, int step,
                      const std::vector<Eigen::Vector2d>& wps, Writer<wire::Waypoint>* out) {
  for (size_t i = 0; i < ids.size(); ++i) {
    wire::Waypoint w;
    w.agent_id = ids[i];
    w.formation_id = formation;
    w.step = step;
    w.stamp_ns = node.Stamp(step);
    w.x_m = wps[i].x();
    w.y_m = wps[i].y();
    w.max_speed_m_s = node.layout().agent_speed_m_s;
    out->Write(w);
  }
}

class PlannerNode {
 public:
  PlannerNode(const NodeArgs& a, int formation);
  int Run();

 private:
  void AwaitPeers();
  // Step k's estimate and probe into *we, *pr; false when either is missing. Consensus mode has
  // no single point of failure in the loop: once the mapper has been heard, it gets
  // step_budget::kMapperTimeouts agent timeouts, then the planner goes on with its last probe.
  bool Receive(int k, wire::CenterEstimate* we, wire::MapProbe* pr);
  // e_ from the estimate of step k when valid; false when there is no valid one yet.
  bool Valid(int k, const wire::CenterEstimate& we);
  // An input of step k missing: fatal in lockstep with a central fusion, else the step is held.
  void Missing(int k, const std::string& what);

  Node node_;
  const MissionLayout& lo_;
  const int formation_;
  const std::vector<int> ids_;
  FormationPlanner planner_;
  std::unique_ptr<Reader<wire::CenterEstimate>> est_r_;
  std::unique_ptr<Reader<wire::MapProbe>> probe_r_;
  std::unique_ptr<Writer<wire::Waypoint>> wp_w_;
  PeerWatch mapper_{1};
  wire::MapProbe last_probe_;
  CenterEstimate e_;  // the last valid estimate
  bool have_valid_ = false;
  long long invalid_ = 0;
};

int CheckedFormation(const MissionLayout& lo, int formation) {
  CheckFormation(lo, formation);
  return formation;
}

FormationPlanner PlannerOf(const Node& node, int f) {
  const MissionLayout& lo = node.layout();
  const FormationSpec& fs = lo.formations[static_cast<size_t>(f)];
  return FormationPlanner(ForFormation(PlannerOptionsFor(node.scenario()), lo.seed, f), fs.offsets, fs.start_center,
                          fs.spin_rad_per_step);
}

PlannerNode::PlannerNode(const NodeArgs& a, int formation)
    : node_(a, ParticipantName("planner", formation), -1, formation),
      lo_(node_.layout()),
      formation_(CheckedFormation(lo_, formation)),
      ids_(AgentsOf(lo_, formation)),
      planner_(PlannerOf(node_, formation)),
      est_r_(node_.dds().CreateReader<wire::CenterEstimate>()),
      probe_r_(node_.dds().CreateReader<wire::MapProbe>()),
      wp_w_(node_.dds().CreateWriter<wire::Waypoint>({FormationPartition(formation)})) {}  // its agents only

void PlannerNode::AwaitPeers() {
  // The estimate's writers: one fusion per formation, or (consensus) every agent.
  const int est_writers =
      lo_.consensus ? static_cast<int>(AgentLayout(lo_).size()) : static_cast<int>(lo_.formations.size());
  node_.AwaitPeers(
      "coplan-planner " + std::to_string(formation_),
      {Need("CenterEstimate writers", *est_r_, est_writers), Need("MapProbe writers (the mapper)", *probe_r_, 1),
       Need("Waypoint readers (the formation's agents)", *wp_w_, static_cast<int>(ids_.size()))});
}

bool PlannerNode::Receive(int k, wire::CenterEstimate* we, wire::MapProbe* pr) {
  const int f = formation_;
  const bool have_e = est_r_->TakeIf(we, node_.FormationInputWait(k, step_budget::kProbesDue, k > 0),
                                     [&](const wire::CenterEstimate& x) { return x.formation_id == f && x.step == k; });
  if (have_e) node_.Mark(k, "est_in");
  const auto due = k == 0 ? node_.FirstLoopWait(node_.WaitFor(k, step_budget::kProbesDue))
                          : node_.WaitFor(k, step_budget::kProbesDue);
  const auto heard_wait =
      lo_.consensus && !node_.realtime() ? step_budget::kMapperTimeouts * node_.agent_timeout() : due;
  bool have_p = have_e && probe_r_->TakeIf(pr, mapper_.Wait(0, due, heard_wait),
                                           [&](const wire::MapProbe& x) { return x.formation_id == f && x.step == k; });
  if (have_p) {
    node_.Mark(k, "probe_in");
    if (mapper_.Heard(0) == PeerWatch::Change::kBack)
      std::cerr << "coplan-planner " << f << ": mapper back at step " << k << "\n";
    last_probe_ = *pr;
  } else if (have_e && lo_.consensus && mapper_.heard(0)) {
    if (mapper_.Silent(0) == PeerWatch::Change::kLost)
      std::cerr << "coplan-planner " << f << ": mapper silent at step " << k << ", planning on its last probe\n";
    *pr = last_probe_;
    have_p = true;
  }
  est_r_->Discard([&](const wire::CenterEstimate& x) { return x.formation_id != f || x.step <= k; });
  probe_r_->Discard([&](const wire::MapProbe& x) { return x.formation_id != f || x.step <= k; });
  return have_e && have_p;
}

bool PlannerNode::Valid(int k, const wire::CenterEstimate& we) {
  if (FromWire(we, &e_)) {
    have_valid_ = true;
  } else if (IsPowerOfTen(++invalid_)) {
    std::cerr << "coplan-planner " << formation_ << ": an invalid CenterEstimate at step " << k
              << " (not finite): " << (have_valid_ ? "planning on the last valid one" : "no waypoints yet") << "; "
              << invalid_ << " so far\n";
  }
  return have_valid_;
}

void PlannerNode::Missing(int k, const std::string& what) {
  if (node_.MissingFormationInputIsFatal())
    throw std::runtime_error("planner " + std::to_string(formation_) + ": " + what + " for step " + std::to_string(k));
  // Realtime or consensus: no new waypoints this step (the agents keep their target or plan locally).
}

int PlannerNode::Run() {
  AwaitPeers();
  std::vector<Eigen::Vector2d> wps;
  for (int k = 0; k < lo_.steps; ++k) {
    node_.AtStep(k);
    wire::CenterEstimate we;
    wire::MapProbe pr;
    if (!Receive(k, &we, &pr)) {
      Missing(k, "no input");
      continue;
    }
    if (!Valid(k, we)) {  // as a missing input
      Missing(k, "no valid CenterEstimate");
      continue;
    }
    PlannerInput in = ToPlannerInput(e_, pr.z_bar, Eigen::Vector2d(pr.z_bar_x, pr.z_bar_y));
    in.has_info_target = pr.has_target;
    in.info_target = Eigen::Vector2d(pr.target_x_m, pr.target_y_m);
    planner_.Plan(k, in, &wps);
    node_.Mark(k, "wp_out");
    PublishWaypoints(node_, formation_, ids_, k + 1, wps, wp_w_.get());
  }
  wp_w_->WaitForAcks(std::chrono::seconds(2));
  return kExitOk;
}

}  // namespace

int RunPlanner(const NodeArgs& a, int formation) { return PlannerNode(a, formation).Run(); }

}  // namespace coplan
