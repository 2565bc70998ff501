#include "coplan/outage_log.hpp"

#include <algorithm>

namespace coplan {

void OutageLog::Observe(int k, const std::vector<int>& agents, const std::vector<int>& missing) {
  for (int id : agents) {
    Run& r = runs_[id];
    const bool miss = std::find(missing.begin(), missing.end(), id) != missing.end();
    if (!miss) {
      if (r.lost) {
        Outage& o = log_[id];
        if (o.outages == 1 && o.back_step < 0) o.back_step = k;
      }
      r = Run{};
      continue;
    }
    if (r.start < 0) r.start = k;
    if (!r.lost && k - r.start + 1 >= min_steps_) {
      r.lost = true;
      Outage& o = log_[id];
      if (o.outages == 0) o.from_step = r.start;
      ++o.outages;
    }
  }
}

}  // namespace coplan
