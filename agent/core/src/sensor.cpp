#include "coplan/sensor.hpp"

#include <algorithm>
#include <cmath>

namespace coplan {

uint64_t AgentSeed(uint64_t seed, int formation, int agent) {
  uint64_t z =
      seed + 0x9E3779B97F4A7C15ull * (1 + static_cast<uint64_t>(formation) * 1000003ull + static_cast<uint64_t>(agent));
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double SimulatedSensor::Measure(double x, double y, double t) {
  const double z = truth_->Sample(x, y, t).z + o_.noise_std * noise_.Next();
  return std::min(z, o_.saturation);
}

}  // namespace coplan
