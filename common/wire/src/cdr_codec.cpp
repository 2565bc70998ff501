#include "coplan/cdr_codec.hpp"

#include <cstring>
#include <stdexcept>

namespace coplan {
namespace {

// CDR aligns each primitive to its own size, counted from the end of the encapsulation header.
constexpr size_t kHeader = 4;

class Out {
 public:
  Out() : b_{0x00, 0x01, 0x00, 0x00} {}  // CDR_LE, no options
  template <class P>
  void Prim(P v) {
    Align(sizeof(P));
    const size_t at = b_.size();
    b_.resize(at + sizeof(P));
    std::memcpy(b_.data() + at, &v, sizeof(P));  // the host is little endian (checked below)
  }
  void Field(bool v) { Prim<uint8_t>(v ? 1 : 0); }
  void Field(uint8_t v) { Prim(v); }
  void Field(int32_t v) { Prim(v); }
  void Field(uint32_t v) { Prim(v); }
  void Field(int64_t v) { Prim(v); }
  void Field(uint64_t v) { Prim(v); }
  void Field(float v) { Prim(v); }
  void Field(double v) { Prim(v); }
  void Field(const std::string& s) {
    Prim<uint32_t>(static_cast<uint32_t>(s.size() + 1));
    b_.insert(b_.end(), s.begin(), s.end());
    b_.push_back(0);
  }
  template <class E, size_t N>
  void Field(const std::array<E, N>& a) {
    for (const E& e : a) Field(e);
  }
  template <class E>
  void Field(const std::vector<E>& v) {
    Prim<uint32_t>(static_cast<uint32_t>(v.size()));
    for (const E& e : v) Field(e);
  }
  std::vector<uint8_t> Take() { return std::move(b_); }

 private:
  void Align(size_t n) {
    while ((b_.size() - kHeader) % n) b_.push_back(0);
  }
  std::vector<uint8_t> b_;
};

class In {
  struct Stop {};

 public:
  In(const uint8_t* d, size_t n, bool swap) : d_(d), n_(n), at_(kHeader), swap_(swap) {}
  // Runs f (the fields' reads) and the end check; empty when every read fitted, else why not.
  template <class F>
  std::string Run(F f) {
    try {
      f();
      End();
    } catch (const Stop&) {}
    return error_;
  }
  template <class P>
  void Prim(P* v) {
    Align(sizeof(P));
    Need(sizeof(P));
    uint8_t raw[sizeof(P)];
    std::memcpy(raw, d_ + at_, sizeof(P));
    if (swap_)
      for (size_t i = 0; i < sizeof(P) / 2; ++i) std::swap(raw[i], raw[sizeof(P) - 1 - i]);
    std::memcpy(v, raw, sizeof(P));
    at_ += sizeof(P);
  }
  void Field(bool* v) {
    uint8_t b;
    Prim(&b);
    if (b > 1) Fail("a boolean is " + std::to_string(b) + " (0 or 1)");
    *v = b == 1;
  }
  void Field(uint8_t* v) { Prim(v); }
  void Field(int32_t* v) { Prim(v); }
  void Field(uint32_t* v) { Prim(v); }
  void Field(int64_t* v) { Prim(v); }
  void Field(uint64_t* v) { Prim(v); }
  void Field(float* v) { Prim(v); }
  void Field(double* v) { Prim(v); }
  void Field(std::string* s) {
    uint32_t n;
    Prim(&n);
    if (n == 0) Fail("a string of length 0 (CDR counts its terminating NUL)");
    Need(n);
    if (d_[at_ + n - 1] != 0) Fail("a string without its terminating NUL");
    s->assign(reinterpret_cast<const char*>(d_ + at_), n - 1);
    at_ += n;
  }
  template <class E, size_t N>
  void Field(std::array<E, N>* a) {
    for (E& e : *a) Field(&e);
  }
  template <class E>
  void Field(std::vector<E>* v) {
    uint32_t n;
    Prim(&n);
    // Every element takes at least one byte: a count beyond what is left is a lie, refused before
    // anything is allocated for it.
    if (n > n_ - at_)
      Fail("a sequence of " + std::to_string(n) + " elements in " + std::to_string(n_ - at_) + " bytes");
    v->resize(n);
    for (E& e : *v) Field(&e);
  }
  void End() {
    // Up to 3 bytes of padding may follow the last field (the vendors pad to 4).
    if (n_ - at_ > 3) Fail(std::to_string(n_ - at_) + " bytes after the last field");
  }

 private:
  void Align(size_t n) { at_ = kHeader + (at_ - kHeader + n - 1) / n * n; }
  void Need(size_t n) {
    if (at_ > n_ || n > n_ - at_)
      Fail("truncated at byte " + std::to_string(std::min(at_, n_)) + " of " + std::to_string(n_));
  }
  [[noreturn]] void Fail(const std::string& why) {
    error_ = why;
    throw Stop{};
  }
  const uint8_t* d_;
  size_t n_, at_;
  bool swap_;
  std::string error_;
};

bool HostIsLittleEndian() {
  const uint16_t one = 1;
  uint8_t b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

#define COPLAN_CDR_OUT(T, n) o.Field(s.n);
#define COPLAN_CDR_IN(T, n) in.Field(&s->n);
#define COPLAN_CDR_TYPE(Type)                                                       \
  void Encode(Out& o, const wire::Type& s) { COPLAN_FIELDS_##Type(COPLAN_CDR_OUT) } \
  void Decode(In& in, wire::Type* s) { COPLAN_FIELDS_##Type(COPLAN_CDR_IN) }
COPLAN_ALL_TYPES(COPLAN_CDR_TYPE)
#undef COPLAN_CDR_TYPE
#undef COPLAN_CDR_IN
#undef COPLAN_CDR_OUT

}  // namespace

std::vector<uint8_t> ToCdr(wire::TopicKind k, const void* p) {
  static_assert(sizeof(double) == 8 && sizeof(float) == 4, "IEEE 754 binary64 and binary32");
  if (!HostIsLittleEndian()) throw std::runtime_error("ToCdr: a big-endian host is not supported");
  Out o;
  wire::VisitKind(k, [&](auto tag) { Encode(o, *static_cast<const decltype(tag)*>(p)); });
  return o.Take();
}

std::string FromCdr(wire::TopicKind k, const uint8_t* data, size_t size, void* out) {
  if (size < kHeader) return "shorter (" + std::to_string(size) + " bytes) than the 4-byte CDR header";
  if (data[0] != 0 || data[1] > 1)
    return "encapsulation " + std::to_string(data[0]) + "," + std::to_string(data[1]) +
           " is not classic CDR (0,0 big endian or 0,1 little endian)";
  const bool little = data[1] == 1;
  In in(data, size, little != HostIsLittleEndian());
  return wire::VisitKind(k, [&](auto tag) {
    using T = decltype(tag);
    return in.Run([&] { Decode(in, static_cast<T*>(out)); });
  });
}

}  // namespace coplan
