#include "coplan/consensus_fusion.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "coplan/invalid.hpp"
#include "coplan/local_quadratic.hpp"

namespace coplan {
namespace {}  // namespace

Eigen::Vector2d MeanOffset(const std::vector<Eigen::Vector2d>& offsets) {
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const auto& o : offsets) m += o;
  return offsets.empty() ? m : Eigen::Vector2d(m / static_cast<double>(offsets.size()));
}

ConsensusPayload Mix(const CommGraph& g, int i, const ConsensusPayload& self,
                     const std::vector<const ConsensusPayload*>& nbrs, const std::vector<int>& nbr_degrees,
                     int own_degree) {
  const auto& ids = g.neighbours(i);
  const bool given = !nbr_degrees.empty() && own_degree >= 0;
  // Metropolis weight of neighbour k: 1 / (1 + max(degree_i, degree_k)), live degrees when given.
  auto w = [&](size_t k) {
    if (!given) return g.Weight(i, ids[k]);
    return 1.0 / (1.0 + std::max(own_degree, nbr_degrees[k]));
  };
  double wi = 1.0;
  for (size_t k = 0; k < ids.size(); ++k)
    if (k < nbrs.size() && nbrs[k]) wi -= w(k);
  auto acc = [](ConsensusPayload* m, double w, const ConsensusPayload& o) {
    m->omega += w * o.omega;
    m->q += w * o.q;
    m->x += w * o.x;
    m->position += w * o.position;
    m->reading += w * o.reading;
    m->usable += w * o.usable;
    m->located += w * o.located;
    m->failed += w * o.failed;
  };
  ConsensusPayload m;  // zero
  acc(&m, wi, self);
  for (size_t k = 0; k < ids.size(); ++k)
    if (k < nbrs.size() && nbrs[k]) acc(&m, w(k), *nbrs[k]);
  return m;
}

ConsensusShare::ConsensusShare(const CooperativeKfOptions& kf, const std::vector<Term>& terms, const RlsOptions& rls,
                               int agents, Eigen::Vector2d offset, Eigen::Vector2d mean_offset)
    : kf_(kf), rls_(terms, rls), agents_(agents), offset_(std::move(offset)), mean_offset_(std::move(mean_offset)) {}

ConsensusPayload ConsensusShare::Open(Phase p, const Eigen::Vector2d& position, double reading) {
  ConsensusPayload m;
  const bool located = position.allFinite(), finite = located && std::isfinite(reading);
  switch (p) {
    case kCentre:  // as the central filter: the centre from every located agent, the initial
                   // value from every finite reading of a located agent
      m.located = located ? 1.0 : 0.0;
      m.position = located ? Eigen::Vector2d(position - offset_) : Eigen::Vector2d::Zero();
      m.usable = finite ? 1.0 : 0.0;
      m.reading = finite ? reading : 0.0;
      break;
    case kGate:
      failed_ = false;
      if (finite && step_) {
        // The geometry of this reading, gated or not (CooperativeKf::identifiable).
        const Eigen::Matrix<double, 1, 6> h = TaylorRow(position - kf_.center());
        m.omega = h.transpose() * h;
        m.usable = 1;
        failed_ = step_->Gate(position, reading) == GateOutcome::kFail;
        m.failed = failed_ ? 1.0 : 0.0;
      }
      break;
    case kInformation:
      m.x = kf_.mean();
      if (finite && step_ && (!failed_ || override_)) {
        const Eigen::Matrix<double, 1, 6> h = TaylorRow(position - kf_.center());
        m.omega = h.transpose() * h;
        m.q = h.transpose() * reading;
        m.usable = 1;
      }
      break;
  }
  return m;
}

void ConsensusShare::Close(Phase p, const ConsensusPayload& m) {
  switch (p) {
    case kCentre:
      step_.reset();
      if (!(m.located > 0) || (!kf_.initialized() && !(m.usable > 0))) {  // nothing heard: predict in place
        if (kf_.initialized()) step_.emplace(&kf_, kf_.center(), 0.0);
        return;
      }
      step_.emplace(&kf_, Eigen::Vector2d(m.position / m.located + mean_offset_),
                    m.usable > 0 ? m.reading / m.usable : 0.0);
      return;
    case kGate:
      // Our own verdict is failed_ (set when the phase opened); the formation's count decides
      // whether the gate is overridden (most readings failing: the prior is wrong).
      override_ = GateOverridden(m.failed, m.usable);
      if (step_) step_->AddGeometry(m.omega);
      return;
    case kInformation: {
      if (!step_) return;
      CooperativeKf::MatX omega = CooperativeKf::MatX::Zero();
      CooperativeKf::VecX q = CooperativeKf::VecX::Zero();
      const double inv_r = 1.0 / kf_.noise_variance();
      const double n = live_ > 0 ? live_ : agents_;  // CM: the average times the agents averaged over
      omega.topLeftCorner<6, 6>() = n * inv_r * m.omega;
      q.head<6>() = n * inv_r * m.q;
      step_->Apply(m.x, omega, q, static_cast<int>(std::lround(n * m.usable)));
      step_.reset();
      if (kf_.smoothed_valid() && kf_.identifiable()) rls_.Update(kf_.smoothed(), kf_.options().ts_s);
      return;
    }
  }
}

ConsensusFusion::ConsensusFusion(const CooperativeKfOptions& kf, const std::vector<Term>& terms, const RlsOptions& rls,
                                 CommGraph graph, int iterations, std::vector<Eigen::Vector2d> offsets)
    : graph_(std::move(graph)), iterations_(iterations) {
  if (static_cast<int>(offsets.size()) != graph_.size())
    throw std::invalid_argument("consensus: one slot offset per agent");
  const Eigen::Vector2d mean = MeanOffset(offsets);
  for (int i = 0; i < graph_.size(); ++i)
    shares_.push_back(
        std::make_unique<ConsensusShare>(kf, terms, rls, graph_.size(), offsets[static_cast<size_t>(i)], mean));
  msgs_.resize(shares_.size());
  next_.resize(shares_.size());
}

ConsensusFusion::ConsensusFusion(const ConsensusFusion& o)
    : graph_(o.graph_),
      iterations_(o.iterations_),
      msgs_(o.msgs_),
      next_(o.next_),
      max_disagreement_(o.max_disagreement_) {
  for (const auto& s : o.shares_) shares_.push_back(std::make_unique<ConsensusShare>(*s));
}

std::unique_ptr<FusionStage> ConsensusFusion::Clone() const { return std::make_unique<ConsensusFusion>(*this); }

void ConsensusFusion::Step(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& readings) {
  const int n = agents();
  const Eigen::Vector2d none(NAN, NAN);
  for (auto phase : {ConsensusShare::kCentre, ConsensusShare::kGate, ConsensusShare::kInformation}) {
    for (int i = 0; i < n; ++i) {
      const size_t u = static_cast<size_t>(i);
      msgs_[u] =
          shares_[u]->Open(phase, u < positions.size() ? positions[u] : none, u < readings.size() ? readings[u] : NAN);
    }
    std::vector<const ConsensusPayload*> nb;
    for (int it = 0; it < iterations_; ++it) {
      for (int i = 0; i < n; ++i) {
        nb.clear();
        for (int j : graph_.neighbours(i)) nb.push_back(&msgs_[static_cast<size_t>(j)]);
        next_[static_cast<size_t>(i)] = Mix(graph_, i, msgs_[static_cast<size_t>(i)], nb);
      }
      msgs_.swap(next_);
    }
    for (int i = 0; i < n; ++i) shares_[static_cast<size_t>(i)]->Close(phase, msgs_[static_cast<size_t>(i)]);
  }
  max_disagreement_ = std::max(max_disagreement_, Disagreement());
}

double ConsensusFusion::Disagreement() const {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& sh : shares_) {
    if (!sh->kf().initialized()) continue;
    lo = std::min(lo, sh->kf().estimate().q_now(0));
    hi = std::max(hi, sh->kf().estimate().q_now(0));
  }
  return hi >= lo ? hi - lo : 0.0;
}

}  // namespace coplan
