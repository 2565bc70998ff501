// Deterministic random streams shared by the simulated sensors and the ensemble estimator.
#pragma once
#include <cstdint>
#include <random>

namespace coplan {

// Deterministic N(0,1) stream: mt19937_64 + Box-Muller written out (std::normal_distribution
// is implementation-defined, so it is not used where processes must agree).
class GaussianStream {
 public:
  explicit GaussianStream(uint64_t seed) : rng_(seed) {}
  double Next();
  // Uniform in [0, 1) from the top 53 bits of the same engine.
  double Uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace coplan
