#include "coplan/consensus_fusion.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace coplan {
namespace {

bool Fail(std::string* e, const std::string& m) {
  if (e) *e = m;
  return false;
}

}  // namespace

bool CommGraph::Parse(const std::string& spec, int n, CommGraph* out, std::string* error) {
  if (n < 1) return Fail(error, "no agents");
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
        return Fail(error, "edge '" + edge + "' is not A-B (known graphs: all, ring, line, or an edge list 0-1,1-2)");
      }
      if (a < 0 || a >= n || b < 0 || b >= n)
        return Fail(error, "edge '" + edge + "' names an agent outside 0.." + std::to_string(n - 1));
      if (a == b) return Fail(error, "edge '" + edge + "' is a self loop");
      add(a, b);
    }
  }
  if (!g.Connected()) return Fail(error, "graph '" + spec + "' is disconnected: consensus cannot reach every agent");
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

ConsensusFusion::ConsensusFusion(const CooperativeKfOptions& kf, const std::vector<Term>& terms, const RlsOptions& rls,
                                 CommGraph graph, int iterations, std::vector<Eigen::Vector2d> offsets)
    : graph_(std::move(graph)), iterations_(iterations), offsets_(std::move(offsets)), ts_s_(kf.ts_s) {
  if (static_cast<int>(offsets_.size()) != graph_.size()) throw std::invalid_argument("consensus: one slot offset per agent");
  for (const auto& o : offsets_) mean_offset_ += o;
  mean_offset_ /= static_cast<double>(offsets_.size());
  for (int i = 0; i < graph_.size(); ++i) {
    kf_.push_back(std::make_unique<CooperativeKf>(kf));
    rls_.push_back(std::make_unique<Rls>(terms, rls));
  }
  msgs_.resize(kf_.size());
  next_.resize(kf_.size());
}

void ConsensusFusion::Average(std::vector<Message>* msgs) {
  const int n = graph_.size();
  for (int it = 0; it < iterations_; ++it) {
    for (int i = 0; i < n; ++i) {
      const Message& self = (*msgs)[static_cast<size_t>(i)];
      const double wi = graph_.Weight(i, i);
      Message m;
      m.omega = wi * self.omega;
      m.q = wi * self.q;
      m.x = wi * self.x;
      m.position = wi * self.position;
      m.reading = wi * self.reading;
      m.usable = wi * self.usable;
      m.located = wi * self.located;
      m.failed = wi * self.failed;
      for (int j : graph_.neighbours(i)) {
        const Message& o = (*msgs)[static_cast<size_t>(j)];
        const double w = graph_.Weight(i, j);
        m.omega += w * o.omega;
        m.q += w * o.q;
        m.x += w * o.x;
        m.position += w * o.position;
        m.reading += w * o.reading;
        m.usable += w * o.usable;
        m.located += w * o.located;
        m.failed += w * o.failed;
      }
      next_[static_cast<size_t>(i)] = m;
    }
    msgs->swap(next_);
  }
}

void ConsensusFusion::Step(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& readings) {
  const int n = agents();
  const double N = static_cast<double>(n);
  auto located = [&](int i) { return i < static_cast<int>(positions.size()) && positions[static_cast<size_t>(i)].allFinite(); };
  auto finite = [&](int i) {
    return i < static_cast<int>(positions.size()) && positions[static_cast<size_t>(i)].allFinite() &&
           i < static_cast<int>(readings.size()) && std::isfinite(readings[static_cast<size_t>(i)]);
  };
  // A. centre and initial value.
  for (int i = 0; i < n; ++i) {
    Message& m = msgs_[static_cast<size_t>(i)];
    m = Message{};
    // As the central filter: the centre from every located agent, the initial value from every
    // finite reading of a located agent.
    m.located = located(i) ? 1.0 : 0.0;
    m.position = located(i) ? Eigen::Vector2d(positions[static_cast<size_t>(i)] - offsets_[static_cast<size_t>(i)]) : Eigen::Vector2d::Zero();
    m.usable = finite(i) ? 1.0 : 0.0;
    m.reading = finite(i) ? readings[static_cast<size_t>(i)] : 0.0;
  }
  Average(&msgs_);
  std::vector<Eigen::Vector2d> center(static_cast<size_t>(n));
  std::vector<bool> active(static_cast<size_t>(n), false);
  for (int i = 0; i < n; ++i) {
    const Message& m = msgs_[static_cast<size_t>(i)];
    CooperativeKf& kf = *kf_[static_cast<size_t>(i)];
    if (!(m.located > 0) || (!kf.initialized() && !(m.usable > 0))) {  // nothing heard: predict in place
      if (kf.initialized()) {
        kf.Begin(kf.center(), 0.0);
        active[static_cast<size_t>(i)] = true;
      }
      continue;
    }
    center[static_cast<size_t>(i)] = m.position / m.located + mean_offset_;
    kf.Begin(center[static_cast<size_t>(i)], m.usable > 0 ? m.reading / m.usable : 0.0);
    center[static_cast<size_t>(i)] = kf.center();
    active[static_cast<size_t>(i)] = true;
  }
  // B. gate decisions against each share's own prior; the override needs the formation's count.
  std::vector<bool> fail(static_cast<size_t>(n), false);
  for (int i = 0; i < n; ++i) {
    Message& m = msgs_[static_cast<size_t>(i)];
    m = Message{};
    const CooperativeKf& kf = *kf_[static_cast<size_t>(i)];
    if (!finite(i) || !active[static_cast<size_t>(i)]) continue;
    m.usable = 1;
    const Eigen::Vector2d d = positions[static_cast<size_t>(i)] - kf.center();
    fail[static_cast<size_t>(i)] = kf.steps() > 0 && !kf.Gate(d, readings[static_cast<size_t>(i)]);
    m.failed = fail[static_cast<size_t>(i)] ? 1 : 0;
  }
  const std::vector<Message> gate = [&] {
    std::vector<Message> g = msgs_;
    Average(&g);
    return g;
  }();
  // C. information contributions and prior means.
  for (int i = 0; i < n; ++i) {
    Message& m = msgs_[static_cast<size_t>(i)];
    m = Message{};
    const CooperativeKf& kf = *kf_[static_cast<size_t>(i)];
    m.x = kf.mean();
    const bool override_gate = gate[static_cast<size_t>(i)].failed > 0 && 2 * gate[static_cast<size_t>(i)].failed > gate[static_cast<size_t>(i)].usable;
    if (!finite(i) || !active[static_cast<size_t>(i)] || (fail[static_cast<size_t>(i)] && !override_gate)) continue;
    const Eigen::Vector2d d = positions[static_cast<size_t>(i)] - kf.center();
    const Eigen::Matrix<double, 1, 6> h = CooperativeKf::ObservationRow(d).head<6>();
    m.omega = h.transpose() * h;
    m.q = h.transpose() * readings[static_cast<size_t>(i)];
    m.usable = 1;
  }
  Average(&msgs_);
  for (int i = 0; i < n; ++i) {
    if (!active[static_cast<size_t>(i)]) continue;
    CooperativeKf& kf = *kf_[static_cast<size_t>(i)];
    const Message& m = msgs_[static_cast<size_t>(i)];
    kf.SetMean(m.x);
    CooperativeKf::MatX omega = CooperativeKf::MatX::Zero();
    CooperativeKf::VecX q = CooperativeKf::VecX::Zero();
    const double inv_r = 1.0 / kf.noise_variance();
    omega.topLeftCorner<6, 6>() = N * inv_r * m.omega;
    q.head<6>() = N * inv_r * m.q;
    kf.ApplyInformation(omega, q, static_cast<int>(std::lround(N * m.usable)));
    kf.Finish();
    if (kf.smoothed_valid()) rls_[static_cast<size_t>(i)]->Update(kf.smoothed(), ts_s_);
  }
  max_disagreement_ = std::max(max_disagreement_, Disagreement());
}

double ConsensusFusion::Disagreement() const {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& k : kf_) {
    if (!k->initialized()) continue;
    lo = std::min(lo, k->estimate().q_now(0));
    hi = std::max(hi, k->estimate().q_now(0));
  }
  return hi >= lo ? hi - lo : 0.0;
}

}  // namespace coplan
