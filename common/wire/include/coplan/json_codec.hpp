// JSON form of every wire type (field names as in the IDL), for coplan-topic and logs.
#pragma once
#include <stdexcept>
#include <string>

#include "coplan/messages.hpp"

namespace coplan {

class JsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One-line JSON of the plain struct of kind k at p. Non-finite numbers are written as the
// strings "NaN", "Infinity" and "-Infinity" (Protobuf's JSON mapping), which FromJson reads back.
std::string ToJson(wire::TopicKind k, const void* p);
// Parses a JSON object into the plain struct of kind k at out. Strict: an unknown key, a wrong
// type, an out-of-range integer or an array of the wrong length throws JsonError naming the key.
// Keys left out keep their zero value.
void FromJson(wire::TopicKind k, const std::string& json, void* out);

template <class T>
std::string ToJson(const T& s) {
  return ToJson(wire::Traits<T>::kind, &s);
}
template <class T>
T FromJson(const std::string& json) {
  T s;
  FromJson(wire::Traits<T>::kind, json, &s);
  return s;
}

}  // namespace coplan
