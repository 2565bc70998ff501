// What a process accepts from the domain: every sample read is checked against the mission's
// bounds before any code sees it, so a malformed or foreign sample can neither index past an
// array nor be taken for another agent's. The check is structural (ids, steps, sizes, the
// positions and counters used as such); numbers inside a well-formed sample (a NaN reading, a
// NaN estimate marked invalid) are the cores' to gate, and they count what they reject.
#pragma once
#include <string>

#include "coplan/messages.hpp"

namespace coplan {

struct InboundBounds {
  int agents = 0;      // agent ids 0..agents-1
  int formations = 0;  // formation ids 0..formations-1
  int steps = 0;       // steps 0..steps (step `steps`: the state after the last step)
  int terms = 0;       // PDE terms of a Parameters sample
  int max_grid_nodes = 1024;  // nodes per axis of a FieldMap
  // Positions (readings, status, waypoints, probes, estimates' centres) inside this box: the
  // domain plus a margin. Default: anywhere finite.
  double x_lo = -1e300, x_hi = 1e300, y_lo = -1e300, y_hi = 1e300;
  double max_abs_reading = 1e12;  // |value| of a valid Measurement (no sensor reads beyond)
  double max_abs_theta = 1e3;     // |theta_i| of Parameters: 1e3 m2/s, m/s or 1/s is no physical field
  bool IsValid(std::string* error) const;
};

// Empty when the sample may be used; else why not, naming the field ("agent_id 7: not in 0..3").
std::string WhyInadmissible(const wire::Measurement& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::AgentStatus& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::CenterEstimate& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::Parameters& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::MapProbe& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::FieldMap& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::Waypoint& s, const InboundBounds& b);
std::string WhyInadmissible(const wire::ConsensusMsg& s, const InboundBounds& b);
// The same for the plain struct of kind k at p.
std::string WhyInadmissible(wire::TopicKind k, const void* p, const InboundBounds& b);

}  // namespace coplan
