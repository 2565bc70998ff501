#include "consensus_link.hpp"

#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "coplan/fusion_config.hpp"
#include "coplan/fusion_wire.hpp"
#include "coplan/planner_config.hpp"

namespace coplan {
namespace {

constexpr std::chrono::milliseconds kResendPeriod{20};

CommGraph GraphOf(const MissionLayout& lo, int formation) {
  CommGraph g;
  std::string why;
  if (!CommGraph::Parse(lo.graph, static_cast<int>(lo.formations[static_cast<size_t>(formation)].offsets.size()), &g,
                        &why))
    throw InputError("fusion.graph: " + why);
  return g;
}

}  // namespace

ConsensusLink::ConsensusLink(Node& node, int agent_id, const AgentRef& me)
    : node_(node),
      id_(agent_id),
      me_(me),
      ids_(AgentsOf(node.layout(), me.formation)),
      graph_(GraphOf(node.layout(), me.formation)),
      share_(KfOptionsFor(node.scenario()), node.layout().terms, RlsOptionsFor(node.scenario()),
             static_cast<int>(ids_.size()),
             node.layout().formations[static_cast<size_t>(me.formation)].offsets[static_cast<size_t>(me.slot)],
             MeanOffset(node.layout().formations[static_cast<size_t>(me.formation)].offsets)),
      watch_(graph_.size()),
      neighbour_timeouts_(step_budget::NeighbourTimeouts(MaxConsensusDegree(node.layout()))),
      terms_(TermList(node.scenario())) {
  live_ = static_cast<int>(ids_.size());
  missed_in_row_.assign(graph_.neighbours(me.slot).size(), 0);
  out_ = node.dds().CreateWriter<wire::ConsensusMsg>();
  in_ = node.dds().CreateReader<wire::ConsensusMsg>(nullptr, AgentPartitionsOf(ids_));  // the formation's
  const FormationSpec& fs = node.layout().formations[static_cast<size_t>(me.formation)];
  shadow_ = std::make_unique<FormationPlanner>(
      ForFormation(PlannerOptionsFor(node.scenario()), node.layout().seed, me.formation), fs.offsets, fs.start_center,
      fs.spin_rad_per_step);
  probe_ = node.dds().CreateReader<wire::MapProbe>();
  last_probe_.z_bar = NAN;
  // Every agent can become the formation's publisher (see Publishes()).
  est_ = node.dds().CreateWriter<wire::CenterEstimate>();
  par_ = node.dds().CreateWriter<wire::Parameters>();
  // Real time leaves a late message out rather than waiting for it: resending would only cost
  // (every agent of the mission reads ConsensusMsg; at 16 agents the resends were most of their
  // CPU) and arrive after the exchange's deadline (the resend period is longer than an exchange).
  if (!node.realtime()) resender_ = std::thread([this] { ResendLoop(); });
}

ConsensusLink::~ConsensusLink() {
  if (!resender_.joinable()) return;
  // A neighbour may still lack this agent's last message (lost): a few more resends before
  // leaving, or it waits out the neighbour timeout on the final step.
  std::this_thread::sleep_for(5 * kResendPeriod);
  {
    std::lock_guard<std::mutex> g(sent_mutex_);
    stop_ = true;
  }
  stop_cv_.notify_all();
  resender_.join();
}

ConsensusPayload ConsensusLink::Exchange(int k, int phase, ConsensusPayload own) {
  const auto& nb = graph_.neighbours(me_.slot);
  const int L = node_.layout().consensus_iterations;
  for (int it = 0; it < L; ++it) {
    wire::ConsensusMsg m = ToWire(own);
    m.agent_id = id_;
    m.formation_id = me_.formation;
    m.step = k;
    m.phase = phase;
    m.iteration = it;
    m.stamp_ns = node_.Stamp(k);
    const int degree = static_cast<int>(nb.size()) - watch_.lost_count();
    m.degree = degree;
    m.live = live_;
    StartExchange(k, phase, it);
    Send(m);
    std::vector<ConsensusPayload> got(nb.size());
    std::vector<const ConsensusPayload*> ptr(nb.size(), nullptr);
    std::vector<int> degrees(nb.size(), 0);
    for (size_t j = 0; j < nb.size(); ++j) {
      wire::ConsensusMsg r;
      if (!Receive(k, phase, it, j, &r)) continue;
      got[j] = FromWire(r);
      ptr[j] = &got[j];
      degrees[j] = r.degree;
    }
    own = Mix(graph_, me_.slot, own, ptr, degrees, degree);
    share_.SetLive(live_);
    in_->Discard([&](const wire::ConsensusMsg& x) {
      return x.step < k || (x.step == k && (x.phase < phase || (x.phase == phase && x.iteration <= it)));
    });
  }
  return own;
}

void ConsensusLink::StartExchange(int k, int phase, int it) {
  if (!node_.realtime()) return;
  const int L = node_.layout().consensus_iterations;
  const auto now = std::chrono::system_clock::now();
  const auto left =
      std::max(std::chrono::system_clock::duration::zero(), node_.At(k, step_budget::kConsensusDue) - now);
  const double share = step_budget::ConsensusExchangeShare(phase * L + it, step_budget::kConsensusPhases * L);
  exchange_due_ = now + std::chrono::duration_cast<std::chrono::system_clock::duration>(left * share);
}

std::chrono::steady_clock::duration ConsensusLink::NeighbourWait(int k, int nb) const {
  if (node_.realtime()) {
    // Until this exchange's deadline (a lost neighbour: only looked for, it may be back).
    if (watch_.lost(nb)) return std::chrono::steady_clock::duration::zero();
    return std::max(std::chrono::steady_clock::duration::zero(),
                    std::chrono::duration_cast<std::chrono::steady_clock::duration>(exchange_due_ -
                                                                                    std::chrono::system_clock::now()));
  }
  // Lockstep: a lost neighbour is only looked for (it may be back); one not heard yet may still
  // be starting (step timeout); a live one may itself be waiting out a lost neighbour of its
  // own, one timeout per neighbour it has: wait longer than that, or a failure cascades.
  return watch_.Wait(nb, node_.WaitFor(k, 0), node_.agent_timeout() * neighbour_timeouts_);
}

bool ConsensusLink::Receive(int k, int phase, int it, size_t j, wire::ConsensusMsg* r) {
  const int nb = graph_.neighbours(me_.slot)[j];
  const int from = ids_[static_cast<size_t>(nb)];
  const bool expected = node_.realtime() && !watch_.lost(nb);
  expected_ += expected ? 1 : 0;
  if (in_->TakeIf(r, NeighbourWait(k, nb), [&](const wire::ConsensusMsg& x) {
        return x.agent_id == from && x.step == k && x.phase == phase && x.iteration == it;
      })) {
    missed_in_row_[j] = 0;
    live_ = std::min(live_, static_cast<int>(r->live));
    if (watch_.Heard(nb) == PeerWatch::Change::kBack)
      std::cerr << "coplan-agent " << id_ << ": neighbour agent " << from << " is back\n";
    return true;
  }
  missed_ += expected ? 1 : 0;
  // Real time: one late message is left out of its exchange; a whole step of them in a row is a
  // lost neighbour. Lockstep: the wait ran out, lost.
  const int lose_after = node_.realtime() ? step_budget::kConsensusPhases * node_.layout().consensus_iterations : 1;
  if (++missed_in_row_[j] >= lose_after && watch_.Silent(nb) == PeerWatch::Change::kLost) {
    std::cerr << "coplan-agent " << id_ << ": neighbour agent " << from << " silent at step " << k
              << ", consensus goes on without it\n";
    live_ = std::min(live_, static_cast<int>(ids_.size()) - watch_.lost_count());
  }
  return false;
}

void ConsensusLink::Send(const wire::ConsensusMsg& m) {
  std::lock_guard<std::mutex> g(sent_mutex_);
  if (sent_.size() == 2) sent_.erase(sent_.begin());
  sent_.push_back(m);
  if (!out_->Write(m))
    std::cerr << "coplan-agent " << id_ << ": the middleware refused consensus message step " << m.step << " phase "
              << m.phase << " iteration " << m.iteration << "\n";
}

void ConsensusLink::ResendLoop() {
  // A resent message arrives again: the receiver takes the first and Exchange discards the rest.
  std::unique_lock<std::mutex> g(sent_mutex_);
  while (!stop_cv_.wait_for(g, kResendPeriod, [this] { return stop_; }))
    for (const auto& m : sent_) out_->Write(m);
}

void ConsensusLink::Rejoined(int k0) {
  rejoined_at_ = k0;
  rejoin_par_ = node_.dds().CreateReader<wire::Parameters>();
}

void ConsensusLink::AdoptFormationTheta(int k) {
  const int f = me_.formation;
  // An identifier with more rows than this share's: the formation's, never this share's own (it
  // may publish as the formation's publisher, with its own count). Transient-local Parameters
  // give a late reader the latest sample, of whatever step it is by the time the reader matched.
  const long long own = share_.rls().status().updates;
  wire::Parameters p;
  if (!rejoin_par_->TakeIf(&p, std::chrono::milliseconds(0), [&](const wire::Parameters& x) {
        return x.formation_id == f && x.valid && x.updates > own;
      })) {
    rejoin_par_->Discard(
        [&](const wire::Parameters& x) { return x.formation_id != f || !x.valid || x.updates <= own; });
    return;
  }
  ThetaVec theta;
  ThetaMat cov;
  if (FromWire(p, &theta, &cov) && share_.Adopt(theta, cov)) {
    std::cerr << "coplan-agent " << id_ << ": adopted the formation's theta-hat of step " << p.step << " (" << p.updates
              << " rows) at step " << k << ", back since step " << rejoined_at_ << "\n";
  } else {
    std::cerr << "coplan-agent " << id_ << ": the formation's theta-hat of step " << p.step
              << " is not usable; identifying afresh\n";
  }
  rejoin_par_.reset();
}

void ConsensusLink::Step(int k, const Eigen::Vector2d& position, double reading) {
  if (rejoin_par_) AdoptFormationTheta(k);
  // Real time, where an agent can come back: the live count is recounted every step (this
  // agent's own view, then the least any neighbour reports within the step's exchanges: nine
  // hops at L = 3, more than a formation's diameter). Lockstep keeps the least ever seen.
  if (node_.realtime()) live_ = static_cast<int>(ids_.size()) - watch_.lost_count();
  for (auto phase : {ConsensusShare::kCentre, ConsensusShare::kGate, ConsensusShare::kInformation})
    share_.Close(phase, Exchange(k, phase, share_.Open(phase, position, reading)));
  ReportIdentifiability("coplan-agent " + std::to_string(id_), share_.kf(), k, &identifiable_);
  if (!Publishes() || !share_.kf().initialized()) return;
  if (me_.slot != 0 && !took_over_) {
    std::cerr << "coplan-agent " << id_
              << ": the agents of lower slots are silent; publishing the formation's estimate from step " << k << "\n";
    took_over_ = true;
  }
  std::vector<int32_t> lost;
  for (int s : watch_.lost_peers()) lost.push_back(ids_[static_cast<size_t>(s)]);
  est_->Write(ToWire(share_.kf().estimate(), me_.formation, k, node_.Stamp(k), 0, lost));
  par_->Write(ToWire(share_.rls(), terms_, me_.formation, k, node_.Stamp(k)));
}

bool ConsensusLink::Publishes() const {
  // Slot 0 publishes; when it is lost, the lowest slot that has lost, as neighbours, every lower
  // slot takes over (on a ring, agent 1 when agent 0 dies).
  return watch_.StandsIn(me_.slot);
}

std::vector<PeerNeed> ConsensusLink::Needs() {
  // A writer may or may not match its own participant's reader: the formation's others, at least.
  const int others = static_cast<int>(ids_.size()) - 1;
  return {Need("ConsensusMsg writers (the formation's other agents)", *in_, others),
          Need("ConsensusMsg readers (the formation's other agents)", *out_, others),
          Need("MapProbe writers (the mapper)", *probe_, 1)};
}

Eigen::Vector2d ConsensusLink::ShadowWaypoint(int k) {
  // The probe of step k if the mapper sent it (it has, whenever the planner's waypoint came),
  // else the latest one: a stale map is what a fallback has.
  wire::MapProbe p;
  const int f = me_.formation;
  if (probe_->TakeIf(&p, std::chrono::milliseconds(0),
                     [&](const wire::MapProbe& x) { return x.formation_id == f && x.step == k; }))
    last_probe_ = p;
  probe_->Discard([&](const wire::MapProbe& x) { return x.formation_id != f || x.step <= k; });
  const CenterEstimate& e = share_.kf().estimate();
  const double z_bar = std::isfinite(last_probe_.z_bar) ? last_probe_.z_bar : e.q_now(0);
  const Eigen::Vector2d g_bar = std::isfinite(last_probe_.z_bar)
                                    ? Eigen::Vector2d(last_probe_.z_bar_x, last_probe_.z_bar_y)
                                    : Eigen::Vector2d(e.q_now(1), e.q_now(2));
  shadow_->Plan(k, ToPlannerInput(e, z_bar, g_bar), &shadow_wps_);
  return shadow_wps_[static_cast<size_t>(me_.slot)];
}

void ConsensusLink::WriteSummary(const std::string& path) const {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  nlohmann::ordered_json j = {{"agent_id", id_},
                              {"formation", me_.formation},
                              {"filter_steps", share_.kf().steps()},
                              {"unidentifiable_steps", share_.kf().status().unidentifiable_steps},
                              {"consensus_messages_expected", expected_},
                              {"consensus_messages_missed", missed_}};
  nlohmann::ordered_json& theta = j["theta"] = nlohmann::ordered_json::object();
  for (size_t i = 0; i < terms_.size(); ++i) theta[terms_[i]] = share_.rls().theta()(static_cast<Eigen::Index>(i));
  f << j.dump() << "\n";
}

}  // namespace coplan
