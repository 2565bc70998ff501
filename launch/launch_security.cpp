#include "launch_security.hpp"

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "coplan/node.hpp"
#include "coplan/process.hpp"

namespace coplan {

// DDS Security: every process's identity checked before anything starts (exit 2 naming the
// file); without it, one warning for all the processes.
void CheckSecurity(const LaunchArgs& a, const std::vector<Child>& ps) {
  if (a.security.empty()) {
    std::cerr << "coplan-launch: warning: DDS Security is off: any participant on the domain can read and write this "
                 "mission's topics (--security DIR)\n";
    setenv("COPLAN_UNAUTHENTICATED_OK", "1", 1);  // the processes do not repeat it
    return;
  }
  // Fast DDS 2.9.1 (Debian 12) initiates the handshake with DH+MODP-2048 and sends its public
  // key as raw bytes; Cyclone DDS 0.10 expects a DER INTEGER there, so a secure pair fails
  // whenever the Fast DDS side initiates (docs/DEPLOYING.md, "DDS Security").
  if (a.dds == "mixed")
    throw InputError(
        "--security with --dds mixed: a Fast DDS 2.9 participant cannot authenticate with a Cyclone DDS 0.10 one "
        "(their DH key agreement encodings differ); use --dds fast or --dds cyclone");
  for (const auto& c : ps) {
    SecurityOptions so;
    so.dir = std::filesystem::absolute(a.security).lexically_normal().string();
    so.identity = ParticipantName(IdentityRole(c.role), c.index);
    const std::string why = SecurityProblem(so);
    if (!why.empty()) throw InputError("--security " + a.security + ": " + why);
  }
}

void CheckNaming(const LaunchArgs& a) {
  if (a.naming == "ros2" && !a.security.empty())
    throw InputError("--naming ros2 with --security " + a.security +
                     ": the mission's permissions (make-pki.sh) grant coplan's topics and partitions, not ROS 2's; "
                     "secure missions use --naming coplan");
  if (!a.ros2_namespace.empty() && a.naming != "ros2")
    throw InputError("--ros2-namespace " + a.ros2_namespace + " without --naming ros2 (it names ROS 2 topics only)");
}

}  // namespace coplan
