// Order statistics of a sample (nearest-rank percentiles), for latency reports.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

namespace coplan {

// Nearest-rank percentile q in [0, 100] of v (v is sorted in place); NaN for an empty sample.
inline double Percentile(std::vector<double>& v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double rank = std::ceil(q / 100.0 * static_cast<double>(v.size()));
  const size_t i = static_cast<size_t>(std::clamp(rank, 1.0, static_cast<double>(v.size()))) - 1;
  return v[i];
}

}  // namespace coplan
