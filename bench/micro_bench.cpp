// Micro-benchmarks of the pure cores (Google Benchmark):
//   build/bin/coplan-micro-bench [--benchmark_filter=...]
// KF step (N agents), RLS step (M terms), observer step (grid size, cell updates/s), planner step,
// ensemble step (grid, members: the members' own step), the identifier's step at the end of a
// 575-step record (a puff's, a leak's), a replicated agent's step (the mission pipeline, its checkpoint
// and digest) and a replay of the window.
#include <cmath>
#include <map>

#include <benchmark/benchmark.h>

#include "coplan/cooperative_kf.hpp"
#include "coplan/ensemble.hpp"
#include "coplan/exact_field.hpp"
#include "coplan/mission_config.hpp"
#include "coplan/mission_pipeline.hpp"
#include "coplan/observer.hpp"
#include "coplan/planner.hpp"
#include "coplan/rls.hpp"
#include "coplan/sensor.hpp"

namespace coplan {
namespace {

std::vector<Eigen::Vector2d> Ring(int n, double a) {
  std::vector<Eigen::Vector2d> o = {{0, 0}};
  for (int i = 1; i < n; ++i)
    o.emplace_back(a * std::cos(2 * M_PI * i / (n - 1)) * (1 + 0.1 * (i % 2)), a * std::sin(2 * M_PI * i / (n - 1)));
  return o;
}

void BM_KfStep(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  CooperativeKf kf(CooperativeKfOptions{});
  const auto off = Ring(n, 0.3);
  std::vector<Eigen::Vector2d> pos(off.size());
  std::vector<double> rd(off.size());
  GaussianStream g(1);
  int k = 0;
  for (auto _ : st) {
    const Eigen::Vector2d c(1.5 + 0.01 * (k / 2), 1.5);
    for (size_t i = 0; i < off.size(); ++i) {
      pos[i] = c + off[i];
      rd[i] = 500 - 100 * pos[i].squaredNorm() + 20 * g.Next();
    }
    kf.Step(pos, rd);
    benchmark::DoNotOptimize(kf.estimate().q_now(0));
    ++k;
  }
}
BENCHMARK(BM_KfStep)->Arg(4)->Arg(8)->Arg(16);

void BM_RlsStep(benchmark::State& st) {
  const int m = static_cast<int>(st.range(0));
  const Term all[] = {Term::kLap, Term::kZx, Term::kZy, Term::kZ, Term::kZLap, Term::kGrad2};
  std::vector<Term> terms(all, all + m);
  Rls rls(terms, RlsOptions{});
  RlsRow row;
  row.phi = ThetaVec::Ones(m);
  row.cov_phi = ThetaMat::Identity(m, m) * 1e-3;
  row.cov_phi_y = ThetaVec::Zero(m);
  row.var_y = 1.0;
  GaussianStream g(2);
  for (auto _ : st) {
    for (int i = 0; i < m; ++i) row.phi(i) = g.Next();
    row.y = row.phi.sum() * 0.01;
    rls.Update(row);
    benchmark::DoNotOptimize(rls.theta()(0));
  }
}
BENCHMARK(BM_RlsStep)->DenseRange(1, 6);

void BM_ObserverStep(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  ObserverOptions o;
  o.grid = GridGeometry::Spanning(3.5, 3.5, n, n);
  o.substeps = 1;
  o.max_diffusivity = 1e-6;  // one explicit sub-step per call: the figure is per grid sweep
  GlobalObserver obs(o);
  Injection in;
  in.center = Eigen::Vector2d(1.75, 1.75);
  in.z = 100;
  const ThetaVec th = ThetaVec::Constant(1, 1e-6);
  for (auto _ : st) {
    obs.Step({Term::kLap}, th, {in});
    benchmark::DoNotOptimize(obs.values()[static_cast<size_t>(n) * n / 2]);
  }
  st.counters["cell_updates_per_s"] =
      benchmark::Counter(static_cast<double>(n) * n, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ObserverStep)->Arg(64)->Arg(128)->Arg(256)->Arg(512);

void BM_PlannerStep(benchmark::State& st) {
  PlannerOptions o;
  o.dwell = false;
  Planner p(o);
  PlannerInput in;
  in.center = Eigen::Vector2d(1.5, 1.5);
  in.z_hat = 300;
  in.z_bar = 200;
  in.grad_hat = Eigen::Vector2d(100, -50);
  for (auto _ : st) {
    const PlannerStep s = p.Plan(in);
    benchmark::DoNotOptimize(s.next_center.x());
  }
}
BENCHMARK(BM_PlannerStep);

// One ensemble step as coplan-sim runs it: the analysis of 4 readings (a formation over the
// plume) and the forecast of every member, at grid n x n, N members; terms {lap, z_x, z_y}.
// Members carry their own D (prior spread), so the sub-step count varies as in a run.
void BM_EnsembleStep(benchmark::State& st) {
  EnsembleOptions o;
  const int n = static_cast<int>(st.range(0));
  o.grid = GridGeometry::Spanning(3.5, 3.5, n, n);
  o.members = static_cast<int>(st.range(1));
  o.terms = {Term::kLap, Term::kZx, Term::kZy};
  o.identifier.enabled = false;  // the members' step (BM_IdentifierStep has the fits beside them)
  EnsembleEstimator en(o);
  const auto off = Ring(4, 0.3);
  int k = 0;
  for (auto _ : st) {
    std::vector<EnsembleEstimator::Reading> r;
    for (const auto& d : off) r.push_back({1.5 + d.x(), 1.6 + d.y(), 300.0 + 10.0 * std::sin(0.1 * k), 20.0});
    en.Analyse(r);
    en.Forecast();
    ++k;
  }
  st.counters["substeps_max"] = en.status().last_substeps_max;
}
BENCHMARK(BM_EnsembleStep)->Args({36, 100})->Args({36, 50})->Args({48, 100})->Unit(benchmark::kMillisecond);

// The identifier's step (the fits beside the members) at the end of a 575-step record of 4 agents
// circling the room: arg 0 a puff's record (the puff fitted and trusted, the leak stored), arg 1 a
// leak's (the puff fitted and refused, the leak fitted: its double sum, the worst case). Each
// iteration is one more step of the same record (a copy of the identifier, outside the timing).
void BM_IdentifierStep(benchmark::State& st) {
  ExactFieldOptions xo;
  xo.diffusivity_m2_s = 0.004;
  xo.vx_m_s = 0.002;
  xo.vy_m_s = -0.001;
  if (st.range(0) == 0) xo.releases.push_back({8000, 1.2, 2.1, 0.25});
  else xo.sources.push_back({150, 2.2, 1.4, 0.12, 30, 1e300});
  ExactField truth(xo);
  IdentifierOptions io;
  io.source.domain = GridGeometry::Spanning(3.5, 3.5, 36, 36);
  io.source.terms = {Term::kLap, Term::kZx, Term::kZy};
  ReleaseIdentifier id(io);
  GaussianStream noise(5);
  auto step = [&](ReleaseIdentifier* r, int k) {
    const double a = 2 * M_PI * k / 300.0;
    std::vector<RawReading> rs;
    for (const auto& d : Ring(4, 0.3)) {
      const double x = 1.75 + 0.9 * std::cos(a) + d.x(), y = 1.75 + 0.9 * std::sin(a) + d.y();
      rs.push_back({x, y, truth.Sample(x, y, k).z + 20 * noise.Next(), 20.0});
    }
    r->Analyse(rs);
    r->Forecast();
  };
  for (int k = 0; k < 575; ++k) step(&id, k);
  for (auto _ : st) {
    st.PauseTiming();
    ReleaseIdentifier r = id;
    st.ResumeTiming();
    step(&r, 575);
  }
  st.counters["model"] = static_cast<double>(id.model());  // 1 puff, 2 leak
}
BENCHMARK(BM_IdentifierStep)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A replicated agent's step on advection.json (4 agents, the ensemble's 36 x 36 grid, 100
// members, lap + z_x + z_y): the mission pipeline on every agent's reading, the checkpoint kept
// for late readings (a copy of the whole pipeline) and the digest. Counters: the checkpoint's
// ensemble state in bytes (what a snapshot sent whole would weigh).
struct ReplicaBench {
  LoopOptions o = ToLoopOptions(LoadScenario(COPLAN_SOURCE_DIR "/deploy/scenarios/advection.json",
                                             {"estimator.kind=ensemble", "fusion.mode=consensus"}));
  MissionPipeline p{o};
  std::vector<std::vector<Eigen::Vector2d>> pos{1};
  std::vector<std::vector<double>> val{1};
  int k = 0;
  ReplicaBench() {
    for (const auto& d : o.formations[0].offsets) pos[0].push_back(o.formations[0].start_center + d);
    val[0].assign(pos[0].size(), 0.0);
  }
  void Step() {
    for (size_t i = 0; i < pos[0].size(); ++i)
      val[0][i] = 3000 * std::exp(-(pos[0][i] - Eigen::Vector2d(1.8, 1.9)).squaredNorm() / 0.3) + 10 * std::sin(k + i);
    p.Step(k, pos, val, nullptr);
    for (size_t i = 0; i < pos[0].size(); ++i) pos[0][i] = MoveToward(pos[0][i], p.waypoints()[0][i], 0.05, 1.0);
    ++k;
  }
};

void BM_ReplicaStep(benchmark::State& st) {
  ReplicaBench b;
  for (int i = 0; i < 20; ++i) b.Step();  // past the start
  std::map<int, MissionPipeline> checkpoints;
  uint64_t digest = 0;
  for (auto _ : st) {
    b.Step();
    checkpoints.insert_or_assign(b.k % 16, b.p);
    digest ^= b.p.Digest();
  }
  benchmark::DoNotOptimize(digest);
  st.counters["state_bytes"] = static_cast<double>(b.p.mapper().ensemble()->state().size() * sizeof(double));
}
BENCHMARK(BM_ReplicaStep)->Unit(benchmark::kMillisecond);

// A late reading of 4 steps ago: back to the checkpoint, 4 steps replayed.
void BM_ReplicaReplay4(benchmark::State& st) {
  ReplicaBench b;
  for (int i = 0; i < 20; ++i) b.Step();
  const MissionPipeline checkpoint = b.p;
  const auto pos = b.pos;
  const auto val = b.val;
  for (auto _ : st) {
    b.p = checkpoint;
    for (int j = 0; j < 4; ++j) b.p.Step(20 + j, pos, val, nullptr);
  }
}
BENCHMARK(BM_ReplicaReplay4)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace coplan

BENCHMARK_MAIN();
