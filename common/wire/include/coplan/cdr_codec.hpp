// The wire types in classic CDR (XCDR1, little endian, with its 4-byte encapsulation header), the
// encoding both vendors put on the wire for these @final types. This is what a recording (MCAP,
// message encoding "cdr", schema idl/coplan.idl as "omgidl") and the Foxglove pass-through carry,
// so any CDR reader with the IDL decodes them. No DDS: written from the field lists of messages.hpp
// and checked byte for byte against Fast DDS's own serializer (tests/dds/cdr_codec_test.cpp).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "coplan/messages.hpp"

namespace coplan {

// The plain struct of kind k at p, as CDR with its header (CDR_LE).
std::vector<uint8_t> ToCdr(wire::TopicKind k, const void* p);
// Reads CDR (either byte order, as the header says) into the plain struct of kind k at out.
// Empty when it fits; else why not (truncated, a length beyond the data, trailing bytes, a bool
// not 0 or 1, an unknown encapsulation), and out is left unspecified.
std::string FromCdr(wire::TopicKind k, const uint8_t* data, size_t size, void* out);

template <class T>
std::vector<uint8_t> ToCdr(const T& s) {
  return ToCdr(wire::Traits<T>::kind, &s);
}
template <class T>
std::string FromCdr(const std::vector<uint8_t>& bytes, T* out) {
  return FromCdr(wire::Traits<T>::kind, bytes.data(), bytes.size(), out);
}

// idl/coplan.idl as text (the "omgidl" schema of every coplan channel in a recording).
const std::string& CoplanIdl();

}  // namespace coplan
