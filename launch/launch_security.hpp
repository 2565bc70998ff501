#pragma once
#include <vector>

#include "launcher.hpp"
#include "processes.hpp"

namespace coplan {

// DDS Security: every process's identity checked before anything starts (throws InputError
// naming the file); without it, one warning for all the processes.
void CheckSecurity(const LaunchArgs& a, const std::vector<Child>& ps);
// --naming ros2 is refused with security (the grants name coplan's topics), --ros2-namespace
// without it (InputError).
void CheckNaming(const LaunchArgs& a);

}  // namespace coplan
