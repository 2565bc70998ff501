#include "coplan/closed_loop.hpp"

#include <cmath>

namespace coplan {

bool LoopOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(ts_s > 0)) return fail("ts must be > 0");
  if (steps < 1) return fail("steps must be >= 1");
  if (formations.empty()) return fail("at least one formation is needed");
  if (terms.empty()) return fail("at least one term is needed");
  if (!theta_truth.empty() && theta_truth.size() != terms.size()) return fail("theta_truth needs one value per term");
  return true;
}

void CombineParameters(const std::vector<const Rls*>& rls, ThetaVec* theta) {
  if (rls.size() == 1) {
    *theta = rls[0]->theta();
    return;
  }
  const Eigen::Index m = rls[0]->theta().size();
  ThetaMat info = ThetaMat::Zero(m, m);
  ThetaVec b = ThetaVec::Zero(m);
  for (const Rls* r : rls) {
    Eigen::LLT<ThetaMat> llt(r->covariance());
    if (llt.info() != Eigen::Success) continue;
    const ThetaMat I = llt.solve(ThetaMat::Identity(m, m));
    info += I;
    b += I * r->theta();
  }
  Eigen::LLT<ThetaMat> llt(info);
  if (llt.info() == Eigen::Success) *theta = llt.solve(b);
  else *theta = rls[0]->theta();
}

MapScore ScoreMap(const GridGeometry& g, const std::vector<double>& map, FieldSource* truth, double t,
                  std::vector<double>* scratch) {
  truth->SampleGrid(g, t, scratch);
  double se = 0, sx = 0;
  const double amb = truth->ambient();
  for (size_t c = 0; c < map.size(); ++c) {
    const double z = (*scratch)[c];
    const double d = map[c] - z;
    se += d * d;
    sx += (z - amb) * (z - amb);
  }
  MapScore s;
  const double n = static_cast<double>(g.size());
  s.rmse = std::sqrt(se / n);
  const double rms = std::sqrt(sx / n);
  s.rmse_rel = rms > 0 ? s.rmse / rms : (s.rmse > 0 ? 1e300 : 0.0);
  return s;
}

ClosedLoop::ClosedLoop(const LoopOptions& o, FieldSource* truth, FieldSource* scoring)
    : o_(o), truth_(truth), scoring_(scoring), observer_(o.observer) {
  for (size_t f = 0; f < o.formations.size(); ++f) {
    const FormationSpec& fs = o.formations[f];
    kf_.push_back(std::make_unique<CooperativeKf>(o.kf));
    rls_.push_back(std::make_unique<Rls>(o.terms, o.rls));
    formation_.emplace_back(fs.offsets);
    PlannerOptions po = o.planner;
    po.formation_radius_m = formation_.back().radius();
    planner_.push_back(std::make_unique<Planner>(po));
    std::vector<Eigen::Vector2d> pos;
    std::vector<SimulatedSensor> sens;
    for (size_t i = 0; i < fs.offsets.size(); ++i) {
      pos.push_back(fs.start_center + fs.offsets[i]);
      sens.emplace_back(truth, o.sensor, AgentSeed(o.seed, static_cast<int>(f), static_cast<int>(i)));
    }
    formation_.back().Assign(pos, fs.start_center);
    agents_.push_back(pos);
    sensors_.push_back(std::move(sens));
  }
}

void ClosedLoop::Run(const std::function<void(const TraceRow&)>& on_row) {
  const size_t nf = o_.formations.size();
  std::vector<double> readings;
  std::vector<const Rls*> rls_ptrs;
  for (auto& r : rls_) rls_ptrs.push_back(r.get());
  std::vector<Injection> injections(nf);
  std::vector<TraceRow> rows(nf);
  ThetaVec theta_map;
  for (int k = 0; k < o_.steps; ++k) {
    const double t = k * o_.ts_s;
    // 1-2. measure, filter, identify.
    for (size_t f = 0; f < nf; ++f) {
      readings.resize(agents_[f].size());
      for (size_t i = 0; i < agents_[f].size(); ++i)
        readings[i] = sensors_[f][i].Measure(agents_[f][i].x(), agents_[f][i].y(), t);
      kf_[f]->Step(agents_[f], readings);
      if (kf_[f]->smoothed_valid()) rls_[f]->Update(kf_[f]->smoothed(), o_.ts_s);
    }
    // 3. probe the map before injection, score it, then inject and advance.
    MapScore score;
    if (scoring_) score = ScoreMap(observer_.geometry(), observer_.values(), scoring_, t, &truth_grid_);
    std::vector<FieldSample> probes(nf);
    for (size_t f = 0; f < nf; ++f) {
      const CenterEstimate& e = kf_[f]->estimate();
      probes[f] = observer_.Probe(e.center.x(), e.center.y());
      Injection& in = injections[f];
      in.center = e.center;
      in.z = e.q_now(0);
      in.zx = e.q_now(1);
      in.zy = e.q_now(2);
      in.hxx = e.q_now(3);
      in.hxy = e.q_now(4);
      in.hyy = e.q_now(5);
    }
    CombineParameters(rls_ptrs, &theta_map);
    observer_.Step(o_.terms, theta_map, injections);
    // 4-5. plan, move.
    for (size_t f = 0; f < nf; ++f) {
      const CenterEstimate& e = kf_[f]->estimate();
      PlannerInput in;
      in.center = e.center;
      in.z_hat = e.q_now(0);
      in.grad_hat = e.q_now.segment<2>(1);
      in.z_bar = probes[f].z;
      in.grad_bar = Eigen::Vector2d(probes[f].zx, probes[f].zy);
      const PlannerStep ps = planner_[f]->Plan(in);
      TraceRow& r = rows[f];
      r.step = k;
      r.t_s = t;
      r.formation = static_cast<int>(f);
      r.center = e.center;
      r.z_hat = in.z_hat;
      r.z_bar = in.z_bar;
      r.error = in.z_hat - in.z_bar;
      r.rmse = score.rmse;
      r.rmse_rel = score.rmse_rel;
      const ThetaVec& th = rls_[f]->theta();
      r.theta.assign(th.data(), th.data() + th.size());
      r.lyapunov_motion = r.error * (in.grad_hat - in.grad_bar).dot(ps.next_center - e.center);
      r.lyapunov = 0.5 * r.error * r.error;
      if (!o_.theta_truth.empty()) {
        ThetaVec d(th.size());
        for (Eigen::Index i = 0; i < th.size(); ++i) d(i) = o_.theta_truth[i] - th(i);
        r.lyapunov += 0.5 * d.dot(rls_[f]->information() * d);
      }
      for (size_t i = 0; i < agents_[f].size(); ++i)
        agents_[f][i] = MoveToward(agents_[f][i], formation_[f].Waypoint(i, ps.next_center, o_.formations[f].spin_rad_per_step * (k + 1)), o_.agent_speed_m_s, o_.ts_s);
      on_row(r);
    }
  }
}

}  // namespace coplan
