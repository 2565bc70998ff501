// Fuzz target: the inbound check of every topic (inbound.hpp) on samples built from raw bytes
// (the first byte picks the topic; every field, NaN and huge lengths included, comes from the
// bytes; the bytes left give the receiver's step window). Invariants: a sample the check admits
// can be indexed as its consumers index it (the map's nx * ny values, the mission's terms in
// theta and cov, lost agents as agent ids, an agent's health as a known state); every refusal
// has a reason to be counted under, and a window refusal is "stale" or "future".
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "coplan/inbound.hpp"

namespace {

class Bytes {
 public:
  Bytes(const uint8_t* d, size_t n) : d_(d), n_(n) {}
  template <class T>
  void operator()(T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      v = Next() & 1;
    } else {
      // The value's bytes, little end first (every bit pattern: NaNs, infinities, extremes).
      uint64_t bits = 0;
      for (size_t i = 0; i < sizeof(T); ++i) bits |= static_cast<uint64_t>(Next()) << (8 * i);
      if constexpr (std::is_same_v<T, double>) {
        std::memcpy(&v, &bits, sizeof(double));
      } else if constexpr (std::is_same_v<T, float>) {
        const uint32_t b32 = static_cast<uint32_t>(bits);
        std::memcpy(&v, &b32, sizeof(float));
      } else {
        v = static_cast<T>(bits);
      }
    }
  }
  template <class T, size_t N>
  void operator()(std::array<T, N>& a) {
    for (auto& x : a) (*this)(x);
  }
  template <class T>
  void operator()(std::vector<T>& v) {
    uint16_t len;
    (*this)(len);
    v.resize(len % 2048);
    for (auto& x : v) (*this)(x);
  }
  void operator()(std::string& s) {
    uint8_t len;
    (*this)(len);
    s.clear();
    for (int i = 0; i < len; ++i) s.push_back(static_cast<char>(Next()));
  }

 private:
  uint8_t Next() { return at_ < n_ ? d_[at_++] : 0; }
  const uint8_t* d_;
  size_t n_, at_ = 0;
};

// Reads every index a consumer reads of an admitted sample (out of bounds: ASan reports it).
volatile double sink;
void UseAdmitted(const coplan::wire::FieldMap& m, const coplan::InboundBounds&) {
  const size_t n = static_cast<size_t>(m.nx) * m.ny;
  sink = m.values.data()[n - 1];
  if (!m.std_values.empty()) sink = m.std_values.data()[n - 1];
}
void UseAdmitted(const coplan::wire::Parameters& p, const coplan::InboundBounds& b) {
  sink = p.theta.data()[b.terms - 1];
  sink = p.cov.data()[b.terms * b.terms - 1];
}
void UseAdmitted(const coplan::wire::CenterEstimate& e, const coplan::InboundBounds& b) {
  std::vector<int> lost(static_cast<size_t>(b.agents), 0);
  for (int32_t id : e.lost_agents) lost.at(static_cast<size_t>(id)) = 1;
}
void UseAdmitted(const coplan::wire::AgentStatus& s, const coplan::InboundBounds&) {
  if (s.health > coplan::wire::kHealthLast) {
    std::fprintf(stderr, "an unknown health state %d was admitted\n", s.health);
    std::abort();
  }
}
template <class T>
void UseAdmitted(const T&, const coplan::InboundBounds&) {}  // only ids and finite numbers used

#define COPLAN_FILL_FIELD(T, n) fill(s.n);
#define COPLAN_FILL_TYPE(Type) \
  void FillFields(Bytes& fill, coplan::wire::Type& s) { COPLAN_FIELDS_##Type(COPLAN_FILL_FIELD) }
COPLAN_ALL_TYPES(COPLAN_FILL_TYPE)
#undef COPLAN_FILL_TYPE
#undef COPLAN_FILL_FIELD

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace coplan;
  if (size < 1) return 0;
  const auto kind = static_cast<wire::TopicKind>(data[0] % wire::kTopicKinds);
  Bytes fill(data + 1, size - 1);
  InboundBounds b;
  b.agents = 8;
  b.formations = 2;
  b.steps = 1000;
  b.terms = 3;
  b.max_grid_nodes = 1024;
  b.x_lo = b.y_lo = -1;  // a 3.5 m domain with its margin
  b.x_hi = b.y_hi = 4.5;
  wire::VisitKind(kind, [&](auto tag) {
    using T = decltype(tag);
    T s;
    FillFields(fill, s);
    const std::string why = WhyInadmissible(s, b);
    if (why != WhyInadmissible(kind, &s, b)) {
      std::fprintf(stderr, "the kind-dispatched check disagrees: %s\n", why.c_str());
      std::abort();
    }
    if (why.empty()) UseAdmitted(s, b);
    if (!why.empty() && RefusalReason(why).empty()) {
      std::fprintf(stderr, "a refusal without a reason: %s\n", why.c_str());
      std::abort();
    }
    if constexpr (wire::HasStep<T>::value) {
      // The receiver's window, from the bytes left.
      int32_t current = 0, clock = 0;
      uint8_t behind = 0, ahead = 0;
      fill(current);
      fill(clock);
      fill(behind);
      fill(ahead);
      StepWindow w;
      w.behind = behind;
      w.ahead = static_cast<int>(ahead) - 128;  // negative: no ahead side
      const std::string out = WhyOutsideWindow(static_cast<int>(s.step), current, clock, w);
      const std::string reason = out.empty() ? "" : RefusalReason(out);
      if (!out.empty() && reason != "stale" && reason != "future") {
        std::fprintf(stderr, "a window refusal counted as '%s': %s\n", reason.c_str(), out.c_str());
        std::abort();
      }
    }
    return 0;
  });
  return 0;
}
