#include <arpa/inet.h>

#include "coplan/transport.hpp"

namespace coplan {

bool ParseVendor(const std::string& s, Vendor* v) {
  if (s == "fast") *v = Vendor::kFast;
  else if (s == "cyclone") *v = Vendor::kCyclone;
  else return false;
  return true;
}

const char* VendorName(Vendor v) { return v == Vendor::kFast ? "fast" : "cyclone"; }

bool TransportOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (domain_id < 0 || domain_id > 232) return fail("domain id " + std::to_string(domain_id) + " out of range [0, 232]");
  in_addr a;
  for (const auto& i : interfaces)
    if (inet_pton(AF_INET, i.c_str(), &a) != 1) return fail("interface '" + i + "' is not an IPv4 address");
  for (const auto& p : peers)
    if (inet_pton(AF_INET, p.c_str(), &a) != 1) return fail("peer '" + p + "' is not an IPv4 address");
  return true;
}

Participant::Participant(const TransportOptions& o) : o_(o) {
  std::string why;
  if (!o.IsValid(&why)) throw TransportError(why);
  backend_ = o.vendor == Vendor::kFast ? MakeFastBackend(o) : MakeCycloneBackend(o);
}

Participant::~Participant() = default;

}  // namespace coplan
