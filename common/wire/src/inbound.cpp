#include "coplan/inbound.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace coplan {
namespace {

// Collects the first failed rule of a sample.
class Rules {
 public:
  // An id or counter in [lo, hi].
  Rules& Range(const char* field, long long v, long long lo, long long hi) {
    if (why_.empty() && (v < lo || v > hi)) {
      std::ostringstream m;
      m << field << " " << v << ": not in " << lo << ".." << hi;
      why_ = m.str();
    }
    return *this;
  }
  Rules& Finite(const char* field, double v) {
    if (why_.empty() && !std::isfinite(v)) why_ = std::string(field) + ": not a finite number";
    return *this;
  }
  Rules& Positive(const char* field, double v) {
    if (why_.empty() && !(v > 0 && std::isfinite(v))) why_ = std::string(field) + ": not a finite number > 0";
    return *this;
  }
  Rules& NonNegative(const char* field, double v) {
    if (why_.empty() && !(v >= 0 && std::isfinite(v))) why_ = std::string(field) + ": not a finite number >= 0";
    return *this;
  }
  Rules& Size(const char* field, size_t n, size_t want) {
    if (why_.empty() && n != want) {
      std::ostringstream m;
      m << field << ": " << n << " values, expected " << want;
      why_ = m.str();
    }
    return *this;
  }
  Rules& Ids(const wire::Measurement& s, const InboundBounds& b) {
    return Agent(s.agent_id, b).Formation(s.formation_id, b).Step(s.step, b);
  }
  Rules& Agent(int id, const InboundBounds& b) { return Range("agent_id", id, 0, b.agents - 1); }
  Rules& Formation(int id, const InboundBounds& b) { return Range("formation_id", id, 0, b.formations - 1); }
  // Step `steps` is the state after the last step (the final waypoint and status).
  Rules& Step(int k, const InboundBounds& b) { return Range("step", k, 0, b.steps); }
  Rules& Position(double x, double y, const InboundBounds& b) {
    Finite("x_m", x).Finite("y_m", y);
    if (why_.empty() && !(x >= b.x_lo && x <= b.x_hi && y >= b.y_lo && y <= b.y_hi)) {
      std::ostringstream m;
      m << "position (" << x << ", " << y << "): outside the domain and its margin";
      why_ = m.str();
    }
    return *this;
  }
  Rules& AtMost(const char* field, double v, double bound) {
    if (why_.empty() && !(std::abs(v) <= bound)) {
      std::ostringstream m;
      m << field << " " << v << ": beyond +-" << bound;
      why_ = m.str();
    }
    return *this;
  }
  std::string why() const { return why_; }

 private:
  std::string why_;
};

}  // namespace

bool InboundBounds::IsValid(std::string* error) const {
  if (agents >= 1 && formations >= 1 && formations <= agents && steps >= 1 && terms >= 0 && max_grid_nodes >= 1 &&
      x_lo < x_hi && y_lo < y_hi && max_abs_reading > 0 && max_abs_theta > 0)
    return true;
  if (error)
    *error =
        "inbound bounds need agents >= formations >= 1, steps >= 1, terms >= 0, a box with lo < hi, positive value "
        "bounds";
  return false;
}

std::string WhyInadmissible(const wire::Measurement& s, const InboundBounds& b) {
  Rules r;
  // A position's std beyond the box's diagonal says nothing of where the reading was (and would
  // make every step "held still" for the paper's identifier).
  r.Ids(s, b).Position(s.x_m, s.y_m, b).NonNegative("noise_std", s.noise_std).NonNegative("pos_std_m", s.pos_std_m);
  r.AtMost("pos_std_m", s.pos_std_m, std::hypot(b.x_hi - b.x_lo, b.y_hi - b.y_lo));
  if (s.valid)
    r.Finite("value", s.value).AtMost("value", s.value, b.max_abs_reading);  // an invalid reading's value is not used
  return r.why();
}

std::string WhyInadmissible(const wire::AgentStatus& s, const InboundBounds& b) {
  return Rules()
      .Agent(s.agent_id, b)
      .Formation(s.formation_id, b)
      .Step(s.step, b)
      .Position(s.x_m, s.y_m, b)
      .NonNegative("speed_limit_m_s", s.speed_limit_m_s)
      .Range("health", s.health, 0, wire::kHealthLast)
      .why();
}

std::string WhyInadmissible(const wire::CenterEstimate& s, const InboundBounds& b) {
  Rules r;
  r.Formation(s.formation_id, b)
      .Step(s.step, b)
      .Finite("center_x_m", s.center_x_m)
      .Finite("center_y_m", s.center_y_m)
      .Position(s.center_x_m, s.center_y_m, b);
  r.Range("lost_agents (count)", static_cast<long long>(s.lost_agents.size()), 0, b.agents);
  for (int32_t id : s.lost_agents) r.Range("lost_agents[]", id, 0, b.agents - 1);
  if (s.valid) {  // bounded by physics before use: the field within the sensor's range, variances >= 0
    for (double q : s.q_now) r.Finite("q_now[]", q);
    r.AtMost("q_now[]", s.q_now[0], b.max_abs_reading);
    if (s.has_prev)
      for (double q : s.q_prev) r.Finite("q_prev[]", q);
    for (double c : s.cov_upper) r.Finite("cov_upper[]", c);
    for (int i = 0, at = 0; i < 12; at += 12 - i, ++i) r.NonNegative("cov_upper[] (a variance)", s.cov_upper[at]);
  }
  return r.why();
}

std::string WhyInadmissible(const wire::Parameters& s, const InboundBounds& b) {
  Rules r;
  r.Formation(s.formation_id, b).Step(s.step, b);
  const size_t m = static_cast<size_t>(b.terms);
  r.Size("theta", s.theta.size(), m).Size("cov", s.cov.size(), m * m);
  if (!s.cov_robust.empty()) r.Size("cov_robust", s.cov_robust.size(), m * m);
  // The term list names as many terms as theta has ("lap,z_x": 2).
  size_t named = s.terms.empty() ? 0 : 1;
  for (char c : s.terms) named += c == ',';
  r.Size("terms (names)", named, m);
  for (double t : s.theta) r.AtMost("theta[]", t, b.max_abs_theta);
  // Bounded by physics before use: every covariance finite, no negative variance (its diagonal).
  if (s.cov.size() == m * m) {
    for (double c : s.cov) r.Finite("cov[]", c);
    for (size_t i = 0; i < m; ++i) r.NonNegative("cov[] (a variance)", s.cov[i * m + i]);
  }
  if (s.cov_robust.size() == m * m) {
    for (double c : s.cov_robust) r.Finite("cov_robust[]", c);
    for (size_t i = 0; i < m; ++i) r.NonNegative("cov_robust[] (a variance)", s.cov_robust[i * m + i]);
  }
  return r.why();
}

std::string WhyInadmissible(const wire::MapProbe& s, const InboundBounds& b) {
  Rules r;
  r.Formation(s.formation_id, b).Step(s.step, b).Position(s.x_m, s.y_m, b);
  if (s.has_target)
    r.Finite("target_x_m", s.target_x_m).Finite("target_y_m", s.target_y_m).Position(s.target_x_m, s.target_y_m, b);
  return r.why();
}

std::string WhyInadmissible(const wire::FieldMap& s, const InboundBounds& b) {
  Rules r;
  r.Range("map_id", s.map_id, 0, b.formations).Step(s.step, b);
  r.Range("nx", s.nx, 1, b.max_grid_nodes).Range("ny", s.ny, 1, b.max_grid_nodes);
  r.Finite("x0_m", s.x0_m).Finite("y0_m", s.y0_m);
  r.Positive("dx_m", s.dx_m).Positive("dy_m", s.dy_m);
  const size_t n = static_cast<size_t>(s.nx) * s.ny;
  r.Size("values", s.values.size(), n);
  if (!s.std_values.empty()) r.Size("std_values", s.std_values.size(), n);
  return r.why();
}

std::string WhyInadmissible(const wire::Waypoint& s, const InboundBounds& b) {
  return Rules()
      .Agent(s.agent_id, b)
      .Formation(s.formation_id, b)
      .Step(s.step, b)
      .Position(s.x_m, s.y_m, b)
      .NonNegative("max_speed_m_s", s.max_speed_m_s)
      .why();
}

std::string WhyInadmissible(const wire::ConsensusMsg& s, const InboundBounds& b) {
  Rules r;
  r.Agent(s.agent_id, b).Formation(s.formation_id, b).Step(s.step, b);
  r.Range("phase", s.phase, 0, 2).Range("iteration", s.iteration, 0, 99);  // fusion.consensus_iterations <= 100
  // Metropolis weights divide by 1 + degree; the live count bounds the sum's scale.
  r.Range("degree", s.degree, 0, b.agents - 1).Range("live", s.live, 1, b.agents);
  return r.why();
}

std::string WhyInadmissible(const wire::SensorReading& s, const InboundBounds& b) {
  Rules r;
  r.Agent(s.agent_id, b).NonNegative("noise_std", s.noise_std);
  if (s.valid) r.Finite("value", s.value).AtMost("value", s.value, b.max_abs_reading);
  return r.why();
}

std::string WhyInadmissible(const wire::Pose& s, const InboundBounds& b) {
  Rules r;
  r.Agent(s.agent_id, b);
  if (s.valid)  // a lost localisation's numbers are not used
    r.Position(s.x_m, s.y_m, b)
        .Finite("heading_rad", s.heading_rad)
        .NonNegative("cov_xx", s.cov_xx)
        .Finite("cov_xy", s.cov_xy)
        .NonNegative("cov_yy", s.cov_yy);
  return r.why();
}

std::string WhyInadmissible(const wire::MotionGoal& s, const InboundBounds& b) {
  return Rules()
      .Agent(s.agent_id, b)
      .Step(s.step, b)
      .Position(s.x_m, s.y_m, b)
      .NonNegative("speed_limit_m_s", s.speed_limit_m_s)
      .why();
}

std::string WhyInadmissible(const wire::ReplicaDigest& s, const InboundBounds& b) {
  Rules r;
  r.Agent(s.agent_id, b).Step(s.step, b);
  // A restarted agent's window is empty (first_step = step + 1).
  r.Range("first_step", s.first_step, std::max(0, s.step - kMaxReplicaWindow + 1), s.step + 1);
  const long long words = (b.agents + 63) / 64;
  r.Range("words_per_step", s.words_per_step, words, words);
  const size_t steps = static_cast<size_t>(std::max(0, s.step - s.first_step + 1));
  r.Size("digests", s.digests.size(), steps).Size("used", s.used.size(), steps * static_cast<size_t>(words));
  if (s.wanted.size() % 2 != 0 || s.wanted.size() > 2 * steps * static_cast<size_t>(b.agents))
    r.Size("wanted", s.wanted.size(), 2 * steps * static_cast<size_t>(b.agents));
  for (size_t i = 0; i + 1 < s.wanted.size(); i += 2)
    r.Range("wanted step", s.wanted[i], s.first_step, s.step).Range("wanted agent", s.wanted[i + 1], 0, b.agents - 1);
  return r.why();
}

std::string WhyInadmissible(const wire::ReplicaHistory& s, const InboundBounds& b) {
  Rules r;
  r.Agent(s.for_agent, b).Range("from_agent", s.from_agent, 0, b.agents - 1).Step(s.step, b);
  const size_t n = s.steps.size();
  r.Size("agents", s.agents.size(), n).Size("x_m", s.x_m.size(), n).Size("y_m", s.y_m.size(), n);
  r.Size("value", s.value.size(), n).Size("noise_std", s.noise_std.size(), n).Size("valid", s.valid.size(), n);
  if (!r.why().empty()) return r.why();
  for (size_t i = 0; i < n && r.why().empty(); ++i) {
    r.Range("steps", s.steps[i], i > 0 ? s.steps[i - 1] : 0, s.step).Range("agents", s.agents[i], 0, b.agents - 1);
    r.Range("valid", s.valid[i], 0, 1).Position(s.x_m[i], s.y_m[i], b).NonNegative("noise_std", s.noise_std[i]);
    if (s.valid[i]) r.Finite("value", s.value[i]).AtMost("value", s.value[i], b.max_abs_reading);
  }
  return r.why();
}

std::string RefusalReason(const std::string& why) {
  if (why.find(": stale") != std::string::npos) return "stale";
  if (why.find("beyond the mission's step") != std::string::npos) return "future";
  std::string field = why.substr(0, why.find_first_of(" :"));
  if (field.size() > 2 && field.compare(field.size() - 2, 2, "[]") == 0) field.resize(field.size() - 2);
  return field;
}

bool IsPowerOfTen(long long n) {
  long long p = 1;
  while (p < n && p <= std::numeric_limits<long long>::max() / 10) p *= 10;
  return p == n;
}

bool Windowed(wire::TopicKind k) {
  if (k == wire::TopicKind::kAgentStatus) return false;
  return wire::VisitKind(
      k, [](auto tag) { return wire::HasStep<decltype(tag)>::value; });  // a type without a step has no window
}

bool InsideDomain(double x, double y, double lx, double ly) {
  return x >= -kDomainEdgeTolM && x <= lx + kDomainEdgeTolM && y >= -kDomainEdgeTolM && y <= ly + kDomainEdgeTolM;
}

std::string WhyOutsideWindow(int step, int current, int mission_step, const StepWindow& w) {
  // In 64 bits: a step near the int limits plus the window must not overflow (found by fuzz_inbound).
  if (current >= 0 && step < static_cast<long long>(current) - w.behind)
    return "step " + std::to_string(step) + ": stale, more than " + std::to_string(w.behind) +
           " steps before this process's " + std::to_string(current);
  const long long ref = std::max({static_cast<long long>(current), static_cast<long long>(mission_step), 0LL});
  if (w.ahead >= 0 && step > ref + w.ahead)
    return "step " + std::to_string(step) + ": more than " + std::to_string(w.ahead) +
           " steps beyond the mission's step " + std::to_string(ref);
  return "";
}

void StepEvidence::SetSelf(int agent) {
  std::lock_guard<std::mutex> g(m_);
  self_ = agent;
  Update();
}

void StepEvidence::Heard(int agent, int step) {
  if (agent < 0 || static_cast<size_t>(agent) >= latest_.size()) return;
  std::lock_guard<std::mutex> g(m_);
  latest_[static_cast<size_t>(agent)] = step;  // the latest, not the highest: a restarted agent goes back
  Update();
}

void StepEvidence::Update() {
  int first = -1, second = -1, others = 0;
  for (size_t i = 0; i < latest_.size(); ++i) {
    if (static_cast<int>(i) == self_) continue;
    ++others;
    const int s = latest_[i];
    if (s > first) second = first, first = s;
    else if (s > second) second = s;
  }
  step_ = others >= 2 ? second : first;
}

std::string WhyInadmissible(wire::TopicKind k, const void* p, const InboundBounds& b) {
  return wire::VisitKind(k, [&](auto tag) -> std::string {
    using T = decltype(tag);
    return WhyInadmissible(*static_cast<const T*>(p), b);
  });
}

}  // namespace coplan
