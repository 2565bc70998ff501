// Distributed cooperative filtering with no central node: one filter share per agent, each with
// its own reading and what its neighbours on a communication graph send, L consensus iterations
// per exchange, Metropolis weights.
//
// Algorithm: consensus on measurements with consensus on the prior means, a Kalman-consensus
// filter: G. Battistelli, L. Chisci, G. Mugnai, A. Farina, A. Graziano, "Consensus-based linear
// and nonlinear filtering", IEEE TAC 60(5), 2015 (the CM step: each share averages the agents'
// information contributions (h h'/R, h z/R) and scales by N, which is the centralised update when
// the average is exact); R. Olfati-Saber, "Kalman-consensus filter: optimality, stability, and
// performance", CDC 2009 (the consensus term on the estimates, here an average of the prior
// means, which keeps the shares from drifting apart). Metropolis weights: L. Xiao, S. Boyd,
// S. Lall, "A scheme for robust distributed sensor fusion based on average consensus", IPSN 2005.
//
// One step, per share i (agent i), three exchanges of L iterations each:
//  A. average of (position - slot offset, reading, usable): the formation centre and, on the
//     first step, the initial value -> Begin (initialise or predict);
//  B. average of (gate failed, usable): the gate override (most readings failing means the prior
//     is wrong, as in the central filter);
//  C. average of (Omega_i, q_i, prior mean x_i) -> x_i <- mean of x, then the update with
//     N * average(Omega), N * average(q).
// Identification runs in every share: its own RLS on its own smoothed pair.
// On the complete graph ("all") Metropolis weights average exactly in one iteration, and every
// share equals the central filter to round-off.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coplan/comm_graph.hpp"
#include "coplan/formation_fusion.hpp"

namespace coplan {

// What a share sends its neighbours in one consensus iteration (the payload of ConsensusMsg).
struct ConsensusPayload {
  Eigen::Matrix<double, 6, 6> omega = Eigen::Matrix<double, 6, 6>::Zero();  // h h' (upper used)
  Eigen::Matrix<double, 6, 1> q = Eigen::Matrix<double, 6, 1>::Zero();      // h z
  Eigen::Matrix<double, 9, 1> x = Eigen::Matrix<double, 9, 1>::Zero();      // prior mean
  Eigen::Vector2d position = Eigen::Vector2d::Zero();                       // position - slot offset
  double reading = 0, usable = 0, located = 0, failed = 0;
};

// One consensus iteration at share i: W_ii self + sum_j W_ij neighbour_j, neighbours in the
// graph's order (the same arithmetic in-process and over DDS). A missing neighbour (nullptr:
// lost) gives its weight to self, which keeps the row stochastic.
// degrees: the live neighbour counts of i's neighbours (as they report them) and i's own; empty =
// the graph's (no failure).
ConsensusPayload Mix(const CommGraph& g, int i, const ConsensusPayload& self,
                     const std::vector<const ConsensusPayload*>& nbrs, const std::vector<int>& nbr_degrees = {},
                     int own_degree = -1);

// One agent's share: its filter and its identifier, and the three exchanges of a step.
class ConsensusShare {
 public:
  enum Phase { kCentre = 0, kGate = 1, kInformation = 2 };
  ConsensusShare(const CooperativeKfOptions& kf, const std::vector<Term>& terms, const RlsOptions& rls, int agents,
                 Eigen::Vector2d offset, Eigen::Vector2d mean_offset);
  // The share's own message opening each phase (position and reading of this step; NaN = none).
  ConsensusPayload Open(Phase p, const Eigen::Vector2d& position, double reading);
  // The averaged message closing each phase.
  void Close(Phase p, const ConsensusPayload& averaged);
  // Agents still taking part (the information average is scaled by it); default all.
  void SetLive(int live) { live_ = live; }
  const CooperativeKf& kf() const { return kf_; }
  const Rls& rls() const { return rls_; }
  // A share that rejoins adopts its formation's identifier (Rls::Adopt).
  bool Adopt(const ThetaVec& theta, const ThetaMat& cov) { return rls_.Adopt(theta, cov); }

 private:
  CooperativeKf kf_;
  Rls rls_;
  double agents_;
  int live_ = -1;
  Eigen::Vector2d offset_, mean_offset_;
  // The filter step under way (from the centre phase's close to the information phase's);
  // none when nothing was heard before the filter's first step.
  std::optional<CooperativeKf::InformationStep> step_;
  bool failed_ = false, override_ = false;
};

// A formation's shares, the exchange simulated in-process (coplan-sim's consensus mode). As a
// FusionStage (what coplan-sim's mapper and planner use), the formation is represented by the
// share of its lowest agent id; every share is reachable through the indexed accessors.
class ConsensusFusion : public FusionStage {
 public:
  // offsets: the formation's slot pattern (agent i at slot i, m from the centroid). Each agent
  // contributes its position less its slot offset to the centre's average: at the slots every
  // contribution is the same point and even an inexact average is exact, so a formation held
  // still does not creep (averaging raw positions over a ring biases each share's centre, the
  // planner holds the biased centre, and the formation walks off by that bias every step).
  ConsensusFusion(const CooperativeKfOptions& kf, const std::vector<Term>& terms, const RlsOptions& rls,
                  CommGraph graph, int iterations, std::vector<Eigen::Vector2d> offsets);
  ConsensusFusion(const ConsensusFusion& o);  // every share copied
  ConsensusFusion& operator=(const ConsensusFusion&) = delete;
  // Readings in slot order (agent i at index i); NaN = missing. Agent i's share uses only its own
  // reading and the neighbours' messages (exchanged here in-process).
  void Step(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& readings) override;
  const CenterEstimate& estimate() const override { return estimate(0); }
  const CooperativeKf& kf() const override { return kf(0); }
  const Rls& rls() const override { return rls(0); }
  std::unique_ptr<FusionStage> Clone() const override;
  bool CopyFrom(const FusionStage&) override { return false; }  // Clone: the shares are copied anew
  int agents() const { return static_cast<int>(shares_.size()); }
  const CooperativeKf& kf(int i) const { return shares_[static_cast<size_t>(i)]->kf(); }
  const Rls& rls(int i) const { return shares_[static_cast<size_t>(i)]->rls(); }
  const CenterEstimate& estimate(int i) const { return kf(i).estimate(); }
  // Largest difference between two shares' z at the centre, at the latest step, and so far.
  double Disagreement() const;
  double max_disagreement() const { return max_disagreement_; }

 private:
  CommGraph graph_;
  int iterations_;
  std::vector<std::unique_ptr<ConsensusShare>> shares_;
  std::vector<ConsensusPayload> msgs_, next_;
  double max_disagreement_ = 0;
};

// Slot pattern mean (the centre's offset from the average of position - offset).
Eigen::Vector2d MeanOffset(const std::vector<Eigen::Vector2d>& offsets);

}  // namespace coplan
