#include "coplan/mission_pipeline.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "coplan/consensus_fusion.hpp"

namespace coplan {

MissionPipeline::MissionPipeline(const LoopOptions& o) : o_(RequireValid(o)), mapper_(MapperStageFor(o)) {
  const size_t nf = o.formations.size();
  for (size_t f = 0; f < nf; ++f) {
    const FormationSpec& fs = o.formations[f];
    if (o.consensus) {
      CommGraph g;
      std::string why;
      if (!CommGraph::Parse(o.graph, static_cast<int>(fs.offsets.size()), &g, &why)) throw std::invalid_argument(why);
      fusion_.push_back(std::make_unique<ConsensusFusion>(o.kf, o.terms, o.rls, g, o.consensus_iterations, fs.offsets));
    } else {
      fusion_.push_back(std::make_unique<FormationFusion>(o.kf, o.terms, o.rls, fs.spin_rad_per_step));
    }
    planner_.push_back(std::make_unique<FormationPlanner>(ForFormation(o.planner, o.seed, static_cast<int>(f)),
                                                          fs.offsets, fs.start_center, fs.spin_rad_per_step));
  }
  estimates_.assign(nf, CenterEstimate());
  theta_.resize(nf);
  cov_.resize(nf);
  probes_.resize(nf);
  targets_.assign(nf, Eigen::Vector2d::Zero());
  rows_.resize(nf);
  waypoints_.resize(nf);
}

MissionPipeline::MissionPipeline(const MissionPipeline& o)
    : o_(o.o_),
      mapper_(o.mapper_),
      estimates_(o.estimates_),
      theta_(o.theta_),
      cov_(o.cov_),
      probes_(o.probes_),
      targets_(o.targets_),
      raw_(o.raw_),
      rows_(o.rows_),
      waypoints_(o.waypoints_) {
  for (const auto& f : o.fusion_) fusion_.push_back(f->Clone());
  for (const auto& p : o.planner_) planner_.push_back(std::make_unique<FormationPlanner>(*p));
}

MissionPipeline& MissionPipeline::operator=(const MissionPipeline& o) {
  if (this == &o) return *this;
  // Stage by stage into this pipeline's own storage where the kinds match (a replica copies a
  // checkpoint every step).
  o_ = o.o_;
  mapper_ = o.mapper_;
  fusion_.resize(o.fusion_.size());
  for (size_t f = 0; f < o.fusion_.size(); ++f)
    if (!(fusion_[f] && fusion_[f]->CopyFrom(*o.fusion_[f]))) fusion_[f] = o.fusion_[f]->Clone();
  planner_.resize(o.planner_.size());
  for (size_t f = 0; f < o.planner_.size(); ++f) {
    if (planner_[f]) *planner_[f] = *o.planner_[f];
    else planner_[f] = std::make_unique<FormationPlanner>(*o.planner_[f]);
  }
  estimates_ = o.estimates_;
  theta_ = o.theta_;
  cov_ = o.cov_;
  probes_ = o.probes_;
  targets_ = o.targets_;
  raw_ = o.raw_;
  rows_ = o.rows_;
  waypoints_ = o.waypoints_;
  return *this;
}

namespace {

// FNV-1a over 64-bit words, in four interleaved lanes (word i to lane i % 4: four independent
// multiply chains run at once), folded into one at the end.
class Fnv {
 public:
  void Add(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    uint64_t& h = h_[n_++ & 3];
    h = (h ^ bits) * kPrime;
  }
  void Add(const double* p, size_t n) {
    for (size_t i = 0; i < n; ++i) Add(p[i]);
  }
  uint64_t value() const {
    uint64_t h = kBasis;
    for (uint64_t lane : h_) h = (h ^ lane) * kPrime;
    return h;
  }

 private:
  static constexpr uint64_t kBasis = 0xcbf29ce484222325ULL, kPrime = 0x100000001b3ULL;
  uint64_t h_[4] = {kBasis, kBasis ^ 1, kBasis ^ 2, kBasis ^ 3};
  size_t n_ = 0;
};

}  // namespace

uint64_t MissionPipeline::Digest() const {
  Fnv h;
  if (const EnsembleEstimator* e = mapper_.ensemble()) {
    h.Add(e->state().data(), static_cast<size_t>(e->state().size()));
  } else {
    h.Add(mapper_.map().data(), mapper_.map().size());
  }
  for (size_t f = 0; f < fusion_.size(); ++f) {
    const CenterEstimate& e = fusion_[f]->estimate();
    h.Add(e.q_now.data(), static_cast<size_t>(e.q_now.size()));
    h.Add(e.center.data(), 2);
    const ThetaVec& th = fusion_[f]->rls().theta();
    h.Add(th.data(), static_cast<size_t>(th.size()));
    for (const auto& w : waypoints_[f]) h.Add(w.data(), 2);
  }
  return h.value();
}

ThetaVec MissionPipeline::FusedTheta(ThetaMat* robust_cov) const {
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

void MissionPipeline::Step(int k, const std::vector<std::vector<Eigen::Vector2d>>& positions,
                           const std::vector<std::vector<double>>& readings, FieldSource* scoring,
                           const std::function<void(int, double)>& before_advance) {
  const size_t nf = fusion_.size();
  if (positions.size() != nf || readings.size() != nf)
    throw std::invalid_argument("MissionPipeline::Step: one position and reading list per formation");
  const double t = k * o_.ts_s;
  const double noise = ReadingNoiseStd(o_.sensor.noise_std);
  const bool raw = mapper_.takes_readings();
  const bool info = o_.planner.law == MotionLaw::kInfo;
  // 2. filter and identify; the raw readings in agent-id order (formations in order, slots in order).
  raw_.clear();
  for (size_t f = 0; f < nf; ++f) {
    fusion_[f]->Step(positions[f], readings[f]);
    for (size_t i = 0; raw && i < readings[f].size(); ++i)
      if (std::isfinite(readings[f][i]))
        raw_.push_back({positions[f][i].x(), positions[f][i].y(), readings[f][i], noise});
    estimates_[f] = fusion_[f]->estimate();
    theta_[f] = fusion_[f]->rls().theta();
    cov_[f] = fusion_[f]->rls().covariance();
  }
  // 3. probe the map before injection, score it, then inject and advance.
  //    (The ensemble's map of step k is its forecast, probed and scored before the analysis.)
  MapScore score;
  if (scoring) score = mapper_.Score(scoring, t);
  for (size_t f = 0; f < nf; ++f) probes_[f] = mapper_.Probe(estimates_[f].center);
  if (before_advance) before_advance(k, t);
  mapper_.Advance(estimates_, theta_, cov_, raw_);
  if (raw) {
    const ThetaVec th = mapper_.theta();
    for (size_t f = 0; f < nf; ++f) theta_[f] = th;
  }
  for (size_t f = 0; info && f < nf; ++f) targets_[f] = mapper_.InfoTarget(estimates_[f].center);
  // 4. plan.
  for (size_t f = 0; f < nf; ++f) {
    const CenterEstimate& e = estimates_[f];
    PlannerInput in = ToPlannerInput(e, probes_[f].z, Eigen::Vector2d(probes_[f].zx, probes_[f].zy));
    in.has_info_target = info;
    in.info_target = targets_[f];
    const PlannerStep ps = planner_[f]->Plan(k, in, &waypoints_[f]);
    TraceRow& r = rows_[f];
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
    r.theta.assign(theta_[f].data(), theta_[f].data() + theta_[f].size());
    r.lyapunov_motion = r.error * (in.grad_hat - in.grad_bar).dot(ps.next_center - e.center);
    r.lyapunov = 0.5 * r.error * r.error;
    if (!o_.theta_truth.empty() && !raw) {  // V of Section V is the paper pipeline's
      ThetaVec d(theta_[f].size());
      for (Eigen::Index i = 0; i < d.size(); ++i) d(i) = o_.theta_truth[i] - theta_[f](i);
      r.lyapunov += 0.5 * d.dot(fusion_[f]->rls().information() * d);
    }
  }
}

}  // namespace coplan
