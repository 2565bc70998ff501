// The one helper of every options struct's IsValid(std::string* error): sets the reason, when
// the caller asked for it, and returns false.
#pragma once
#include <string>

namespace coplan {

inline bool Invalid(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}

}  // namespace coplan
