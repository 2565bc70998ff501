// The communication graph of a formation's agents (fusion.graph): who exchanges with whom in
// consensus mode. Part of the mission's layout: the consensus shares mix over it, and every
// process sizes its waits by its degree (step_budget.hpp).
#pragma once
#include <string>
#include <vector>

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

}  // namespace coplan
