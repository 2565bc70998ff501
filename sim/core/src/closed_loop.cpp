#include "coplan/closed_loop.hpp"

#include <cmath>
#include <stdexcept>

namespace coplan {

ClosedLoop::ClosedLoop(const LoopOptions& o, FieldSource* truth, FieldSource* scoring)
    : o_(RequireValid(o)), truth_(truth), scoring_(scoring), mapper_(MapperStageFor(o)) {
  for (size_t f = 0; f < o.formations.size(); ++f) {
    const FormationSpec& fs = o.formations[f];
    if (o.consensus) {
      CommGraph g;
      std::string why;
      if (!CommGraph::Parse(o.graph, static_cast<int>(fs.offsets.size()), &g, &why)) throw std::invalid_argument(why);
      fusion_.push_back(std::make_unique<ConsensusFusion>(o.kf, o.terms, o.rls, g, o.consensus_iterations, fs.offsets));
    } else {
      fusion_.push_back(std::make_unique<FormationFusion>(o.kf, o.terms, o.rls));
    }
    planner_.push_back(std::make_unique<FormationPlanner>(ForFormation(o.planner, o.seed, static_cast<int>(f)),
                                                          fs.offsets, fs.start_center, fs.spin_rad_per_step));
    agents_.push_back(InitialPositions(fs));
    std::vector<SimulatedSensor> sens;
    for (size_t i = 0; i < fs.offsets.size(); ++i)
      sens.emplace_back(truth, o.sensor, AgentSeed(o.seed, static_cast<int>(f), static_cast<int>(i)));
    sensors_.push_back(std::move(sens));
  }
}

double ClosedLoop::max_disagreement(size_t f) const {
  const auto* c = dynamic_cast<const ConsensusFusion*>(fusion_[f].get());
  return c ? c->max_disagreement() : 0.0;
}

ThetaVec ClosedLoop::FusedTheta(ThetaMat* robust_cov) const {
  std::vector<ThetaVec> th;
  std::vector<ThetaMat> cov, robust;
  for (const auto& f : fusion_) {
    th.push_back(f->rls().theta());
    cov.push_back(f->rls().covariance());
    if (robust_cov) robust.push_back(f->rls().robust_covariance());
  }
  if (robust_cov) *robust_cov = mapper_.theta_covariance(th, cov, robust);
  return mapper_.FuseTheta(th, cov);
}

void ClosedLoop::Run(const std::function<void(const TraceRow&)>& on_row,
                     const std::function<void(int, double)>& before_advance) {
  const size_t nf = o_.formations.size();
  std::vector<double> readings;
  std::vector<CenterEstimate>& estimates = estimates_;
  estimates.assign(nf, CenterEstimate());
  std::vector<ThetaVec> theta(nf);
  std::vector<ThetaMat> cov(nf);
  std::vector<FieldSample> probes(nf);
  std::vector<Eigen::Vector2d> targets(nf, Eigen::Vector2d::Zero());
  std::vector<Eigen::Vector2d> waypoints;
  std::vector<RawReading> ens_readings;
  const double noise = ReadingNoiseStd(o_.sensor.noise_std);
  const bool ens = mapper_.takes_readings();
  const bool info = o_.planner.law == MotionLaw::kInfo;
  TraceRow r;
  for (int k = 0; k < o_.steps; ++k) {
    const double t = k * o_.ts_s;
    // 1-2. measure, filter, identify.
    ens_readings.clear();
    for (size_t f = 0; f < nf; ++f) {
      readings.resize(agents_[f].size());
      for (size_t i = 0; i < agents_[f].size(); ++i)
        readings[i] = sensors_[f][i].Measure(agents_[f][i].x(), agents_[f][i].y(), t);
      fusion_[f]->Step(agents_[f], readings);
      for (size_t i = 0; ens && i < readings.size(); ++i)
        ens_readings.push_back({agents_[f][i].x(), agents_[f][i].y(), readings[i], noise});
      estimates[f] = fusion_[f]->estimate();
      theta[f] = fusion_[f]->rls().theta();
      cov[f] = fusion_[f]->rls().covariance();
    }
    // 3. probe the map before injection, score it, then inject and advance.
    //    (The ensemble's map of step k is its forecast, probed and scored before the analysis.)
    MapScore score;
    if (scoring_) score = mapper_.Score(scoring_, t);
    for (size_t f = 0; f < nf; ++f) probes[f] = mapper_.Probe(estimates[f].center);
    if (before_advance) before_advance(k, t);
    mapper_.Advance(estimates, theta, cov, ens_readings);
    if (ens) {
      const ThetaVec th = mapper_.theta();
      for (size_t f = 0; f < nf; ++f) theta[f] = th;
    }
    for (size_t f = 0; info && f < nf; ++f) targets[f] = mapper_.InfoTarget(estimates[f].center);
    // 4-5. plan, move.
    for (size_t f = 0; f < nf; ++f) {
      const CenterEstimate& e = estimates[f];
      PlannerInput in = ToPlannerInput(e, probes[f].z, Eigen::Vector2d(probes[f].zx, probes[f].zy));
      in.has_info_target = info;
      in.info_target = targets[f];
      const PlannerStep ps = planner_[f]->Plan(k, in, &waypoints);
      r.step = k;
      r.t_s = t;
      r.formation = static_cast<int>(f);
      r.center = e.center;
      r.z_hat = in.z_hat;
      r.z_bar = in.z_bar;
      r.error = in.z_hat - in.z_bar;
      r.rmse = score.rmse;
      r.rmse_rel = score.rmse_rel;
      r.truth_empty = score.empty_truth;
      r.theta.assign(theta[f].data(), theta[f].data() + theta[f].size());
      r.lyapunov_motion = r.error * (in.grad_hat - in.grad_bar).dot(ps.next_center - e.center);
      r.lyapunov = 0.5 * r.error * r.error;
      if (!o_.theta_truth.empty() && !ens) {  // V of Section V is the paper pipeline's
        ThetaVec d(theta[f].size());
        for (Eigen::Index i = 0; i < d.size(); ++i) d(i) = o_.theta_truth[i] - theta[f](i);
        r.lyapunov += 0.5 * d.dot(fusion_[f]->rls().information() * d);
      }
      for (size_t i = 0; i < agents_[f].size(); ++i)
        agents_[f][i] = MoveToward(agents_[f][i], waypoints[i], o_.agent_speed_m_s, o_.ts_s);
      on_row(r);
    }
  }
}

}  // namespace coplan
