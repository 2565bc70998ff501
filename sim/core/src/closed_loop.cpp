#include "coplan/closed_loop.hpp"

#include "coplan/consensus_fusion.hpp"

namespace coplan {

ClosedLoop::ClosedLoop(const LoopOptions& o, FieldSource* truth, FieldSource* scoring)
    : o_(RequireValid(o)), truth_(truth), scoring_(scoring), pipeline_(o) {
  for (size_t f = 0; f < o.formations.size(); ++f) {
    const FormationSpec& fs = o.formations[f];
    agents_.push_back(InitialPositions(fs));
    std::vector<SimulatedSensor> sens;
    for (size_t i = 0; i < fs.offsets.size(); ++i)
      sens.emplace_back(truth, o.sensor, AgentSeed(o.seed, static_cast<int>(f), static_cast<int>(i)));
    sensors_.push_back(std::move(sens));
  }
}

double ClosedLoop::max_disagreement(size_t f) const {
  const auto* c = dynamic_cast<const ConsensusFusion*>(&pipeline_.fusion(f));
  return c ? c->max_disagreement() : 0.0;
}

void ClosedLoop::Run(const std::function<void(const TraceRow&)>& on_row,
                     const std::function<void(int, double)>& before_advance) {
  const size_t nf = o_.formations.size();
  std::vector<std::vector<double>> readings(nf);
  for (int k = 0; k < o_.steps; ++k) {
    const double t = k * o_.ts_s;
    // 1. measure.
    for (size_t f = 0; f < nf; ++f) {
      readings[f].resize(agents_[f].size());
      for (size_t i = 0; i < agents_[f].size(); ++i)
        readings[f][i] = sensors_[f][i].Measure(agents_[f][i].x(), agents_[f][i].y(), t);
    }
    // 2-4. filter, identify, map, plan.
    pipeline_.Step(k, agents_, readings, scoring_, before_advance);
    // 5. move.
    for (size_t f = 0; f < nf; ++f) {
      const std::vector<Eigen::Vector2d>& wp = pipeline_.waypoints()[f];
      for (size_t i = 0; i < agents_[f].size(); ++i)
        agents_[f][i] = MoveToward(agents_[f][i], wp[i], o_.agent_speed_m_s, o_.ts_s);
      on_row(pipeline_.rows()[f]);
    }
  }
}

}  // namespace coplan
