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
#include <string>
#include <vector>

#include "coplan/formation_fusion.hpp"

namespace coplan {

// Undirected communication graph over agents 0..n-1 of a formation.
class CommGraph {
 public:
  // spec: "all", "ring", "line", or an edge list "0-1,1-2,2-3". Returns false with the reason on
  // an unknown agent, a self loop, a malformed edge, or a disconnected graph.
  static bool Parse(const std::string& spec, int n, CommGraph* out, std::string* error);
  int size() const { return static_cast<int>(nbrs_.size()); }
  const std::vector<int>& neighbours(int i) const { return nbrs_[static_cast<size_t>(i)]; }
  // Metropolis weight of j's value in i's average (i == j: the self weight).
  double Weight(int i, int j) const;
  bool Connected() const;

 private:
  std::vector<std::vector<int>> nbrs_;
};

// As a FusionStage (what coplan-sim's mapper and planner use), the formation is represented by
// the share of its lowest agent id; every share is reachable through the indexed accessors.
class ConsensusFusion : public FusionStage {
 public:
  // offsets: the formation's slot pattern (agent i at slot i, m from the centroid). Each agent
  // contributes its position less its slot offset to the centre's average: at the slots every
  // contribution is the same point and even an inexact average is exact, so a formation held
  // still does not creep (averaging raw positions over a ring biases each share's centre, the
  // planner holds the biased centre, and the formation walks off by that bias every step).
  ConsensusFusion(const CooperativeKfOptions& kf, const std::vector<Term>& terms, const RlsOptions& rls, CommGraph graph,
                  int iterations, std::vector<Eigen::Vector2d> offsets);
  // Readings in slot order (agent i at index i); NaN = missing. Agent i's share uses only its own
  // reading and the neighbours' messages (exchanged here in-process).
  void Step(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& readings) override;
  const CenterEstimate& estimate() const override { return estimate(0); }
  const CooperativeKf& kf() const override { return kf(0); }
  const Rls& rls() const override { return rls(0); }
  // Largest disagreement seen so far (every Step's Disagreement()).
  double max_disagreement() const { return max_disagreement_; }
  int agents() const { return static_cast<int>(kf_.size()); }
  const CooperativeKf& kf(int i) const { return *kf_[static_cast<size_t>(i)]; }
  const Rls& rls(int i) const { return *rls_[static_cast<size_t>(i)]; }
  const CenterEstimate& estimate(int i) const { return kf_[static_cast<size_t>(i)]->estimate(); }
  // Largest difference between two shares' z at the centre, at the latest step.
  double Disagreement() const;

  // One consensus message: what a share sends its neighbours in one iteration.
  struct Message {
    Eigen::Matrix<double, 6, 6> omega = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> q = Eigen::Matrix<double, 6, 1>::Zero();
    CooperativeKf::VecX x = CooperativeKf::VecX::Zero();
    Eigen::Vector2d position = Eigen::Vector2d::Zero();
    double reading = 0, usable = 0, located = 0, failed = 0;
  };

 private:
  // L rounds of x_i <- sum_j W_ij x_j over the graph, on msgs (one per agent).
  void Average(std::vector<Message>* msgs);
  CommGraph graph_;
  int iterations_;
  std::vector<Eigen::Vector2d> offsets_;
  Eigen::Vector2d mean_offset_ = Eigen::Vector2d::Zero();
  double ts_s_;
  std::vector<std::unique_ptr<CooperativeKf>> kf_;
  std::vector<std::unique_ptr<Rls>> rls_;
  std::vector<Message> msgs_, next_;
  double max_disagreement_ = 0;
};

}  // namespace coplan
