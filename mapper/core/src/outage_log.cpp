#include "coplan/outage_log.hpp"

#include <algorithm>

namespace coplan {
namespace {

// Steps an outage lasted (to `end`, exclusive).
int Length(const OutageLog::Outage& o, int end) { return (o.back_step >= 0 ? o.back_step : end) - o.from_step; }

}  // namespace

void OutageLog::Observe(int k, const std::vector<int>& agents, const std::vector<int>& missing) {
  last_k_ = std::max(last_k_, k);
  for (int id : agents) {
    Agent& a = agents_[id];
    const bool miss = std::find(missing.begin(), missing.end(), id) != missing.end();
    if (!miss) {
      if (a.lost) {
        const Outage ended{a.start, k, 0};
        if (a.longest.from_step < 0 || Length(ended, k) > Length(a.longest, k)) a.longest = ended;
      }
      a.start = -1;
      a.lost = false;
      continue;
    }
    if (a.start < 0) a.start = k;
    if (!a.lost && k - a.start + 1 >= min_steps_) {
      a.lost = true;
      ++a.outages;
    }
  }
}

std::map<int, OutageLog::Outage> OutageLog::outages() const {
  std::map<int, Outage> out;
  for (const auto& [id, a] : agents_) {
    if (a.outages == 0) continue;
    Outage o = a.longest;
    if (a.lost) {
      const Outage ongoing{a.start, -1, 0};
      if (o.from_step < 0 || Length(ongoing, last_k_ + 1) > Length(o, last_k_ + 1)) o = ongoing;
    }
    o.outages = a.outages;
    out[id] = o;
  }
  return out;
}

}  // namespace coplan
