// Smooth interpolation in time between snapshots at (possibly irregular) times: cubic Hermite
// with finite-difference tangents from the neighbouring snapshots (C1 in time).
#pragma once
#include <algorithm>
#include <vector>

#include "coplan/spline.hpp"

namespace coplan {

// sample(n) returns the field sample of snapshot n at the point of interest.
template <class SampleAt>
FieldSample HermiteInTime(const std::vector<double>& times, double t, SampleAt sample) {
  const size_t m = times.size();
  if (m == 1 || t <= times.front()) return sample(0);
  if (t >= times.back()) return sample(m - 1);
  const size_t n = static_cast<size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  const size_t a = n > 0 ? n - 1 : n, b = std::min(n + 2, m - 1);
  const double t0 = times[n], t1 = times[n + 1], h = t1 - t0, u = (t - t0) / h;
  if (u == 0.0) return sample(n);
  const FieldSample p0 = sample(n), p1 = sample(n + 1), pa = sample(a), pb = sample(b);
  const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u;
  const double h01 = -2 * u * u * u + 3 * u * u, h11 = u * u * u - u * u;
  const double ta = times[a], tb = times[b];
  auto mix = [&](double va, double v0, double v1, double vb) {
    const double m0 = (v1 - va) / (t1 - ta), m1 = (vb - v0) / (tb - t0);
    return h00 * v0 + h10 * h * m0 + h01 * v1 + h11 * h * m1;
  };
  FieldSample s;
  s.z = mix(pa.z, p0.z, p1.z, pb.z);
  s.zx = mix(pa.zx, p0.zx, p1.zx, pb.zx);
  s.zy = mix(pa.zy, p0.zy, p1.zy, pb.zy);
  s.zxx = mix(pa.zxx, p0.zxx, p1.zxx, pb.zxx);
  s.zxy = mix(pa.zxy, p0.zxy, p1.zxy, pb.zxy);
  s.zyy = mix(pa.zyy, p0.zyy, p1.zyy, pb.zyy);
  return s;
}

}  // namespace coplan
