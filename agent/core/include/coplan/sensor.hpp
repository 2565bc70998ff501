// A simulated point sensor: samples a truth field with Gaussian noise from a seeded,
// platform-independent generator (same seed -> same readings in every process).
#pragma once
#include <cstdint>
#include <random>

#include "coplan/field_source.hpp"
#include "coplan/random.hpp"

namespace coplan {

// Seed of agent `agent` of formation `formation` for a scenario seed (SplitMix64 mixing).
uint64_t AgentSeed(uint64_t scenario_seed, int formation, int agent);

struct SensorOptions {
  double noise_std = 20.0;   // units
  double saturation = 1e30;  // readings are clipped to this (units; the schema's sensor.saturation)
};

class SimulatedSensor {
 public:
  SimulatedSensor(FieldSource* truth, const SensorOptions& o, uint64_t seed) : truth_(truth), o_(o), noise_(seed) {}
  // Reading at (x, y) m and t s; one noise draw per call, so the call sequence fixes the stream.
  double Measure(double x, double y, double t);

 private:
  FieldSource* truth_;
  SensorOptions o_;
  GaussianStream noise_;
};

}  // namespace coplan
