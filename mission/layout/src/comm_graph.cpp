#include "coplan/comm_graph.hpp"

#include <algorithm>
#include <sstream>

#include "coplan/invalid.hpp"

namespace coplan {

bool CommGraph::Parse(const std::string& spec, int n, CommGraph* out, std::string* error) {
  if (n < 1) return Invalid(error, "no agents");
  CommGraph g;
  g.nbrs_.assign(static_cast<size_t>(n), {});
  auto add = [&](int a, int b) {
    for (int x : g.nbrs_[static_cast<size_t>(a)])
      if (x == b) return;
    g.nbrs_[static_cast<size_t>(a)].push_back(b);
    g.nbrs_[static_cast<size_t>(b)].push_back(a);
  };
  if (spec == "all") {
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) add(a, b);
  } else if (spec == "ring" || spec == "line") {
    for (int a = 0; a + 1 < n; ++a) add(a, a + 1);
    if (spec == "ring" && n > 2) add(n - 1, 0);
  } else {
    std::stringstream ss(spec);
    std::string edge;
    while (std::getline(ss, edge, ',')) {
      const size_t dash = edge.find('-');
      int a = -1, b = -1;
      try {
        size_t na = 0, nb = 0;
        if (dash == std::string::npos) throw std::invalid_argument("no dash");
        a = std::stoi(edge.substr(0, dash), &na);
        b = std::stoi(edge.substr(dash + 1), &nb);
        if (na != dash || nb != edge.size() - dash - 1) throw std::invalid_argument("trailing");
      } catch (const std::exception&) {
        return Invalid(error,
                       "edge '" + edge + "' is not A-B (known graphs: all, ring, line, or an edge list 0-1,1-2)");
      }
      if (a < 0 || a >= n || b < 0 || b >= n)
        return Invalid(error, "edge '" + edge + "' names an agent outside 0.." + std::to_string(n - 1));
      if (a == b) return Invalid(error, "edge '" + edge + "' is a self loop");
      add(a, b);
    }
  }
  if (!g.Connected()) return Invalid(error, "graph '" + spec + "' is disconnected: consensus cannot reach every agent");
  *out = std::move(g);
  return true;
}

bool CommGraph::Connected() const {
  if (nbrs_.empty()) return false;
  std::vector<bool> seen(nbrs_.size(), false);
  std::vector<int> stack = {0};
  seen[0] = true;
  size_t count = 1;
  while (!stack.empty()) {
    const int a = stack.back();
    stack.pop_back();
    for (int b : nbrs_[static_cast<size_t>(a)])
      if (!seen[static_cast<size_t>(b)]) {
        seen[static_cast<size_t>(b)] = true;
        ++count;
        stack.push_back(b);
      }
  }
  return count == nbrs_.size();
}

double CommGraph::Weight(int i, int j) const {
  const auto deg = [&](int a) { return static_cast<double>(nbrs_[static_cast<size_t>(a)].size()); };
  if (i != j) return 1.0 / (1.0 + std::max(deg(i), deg(j)));
  double w = 1.0;
  for (int k : nbrs_[static_cast<size_t>(i)]) w -= 1.0 / (1.0 + std::max(deg(i), deg(k)));
  return w;
}

}  // namespace coplan
