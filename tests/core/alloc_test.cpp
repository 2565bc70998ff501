// The KF, RLS and observer steps allocate nothing in steady state (issue: benchmarks): heap
// allocations are counted over 100 steps after a warm-up; the expected count is exactly zero.
#include <atomic>
#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>

#include "coplan/cooperative_kf.hpp"
#include "coplan/formation_fusion.hpp"
#include "coplan/observer.hpp"
#include "coplan/rls.hpp"
#include "coplan/sensor.hpp"

// Every heap allocation goes through malloc (libstdc++'s operator new and Eigen's aligned
// allocator both call it): this binary interposes malloc and friends, counting, and forwards to
// glibc's own entry points.
namespace {
std::atomic<long> g_allocs{0};
}
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);
void* malloc(size_t n) {
  ++g_allocs;
  return __libc_malloc(n);
}
void* calloc(size_t n, size_t m) {
  ++g_allocs;
  return __libc_calloc(n, m);
}
void* realloc(void* p, size_t n) {
  ++g_allocs;
  return __libc_realloc(p, n);
}
void* memalign(size_t a, size_t n) {
  ++g_allocs;
  return __libc_memalign(a, n);
}
void* aligned_alloc(size_t a, size_t n) { return memalign(a, n); }
int posix_memalign(void** p, size_t a, size_t n) {
  *p = memalign(a, n);
  return *p ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}

namespace coplan {
namespace {

constexpr int kWarmup = 60;  // longer than the smoother's lag: every buffer has reached its size
constexpr int kMeasured = 100;

template <class F>
long AllocationsOver(int steps, F&& step) {
  const long before = g_allocs.load();
  for (int k = 0; k < steps; ++k) step(k);
  return g_allocs.load() - before;
}

struct KfRig {
  std::vector<Eigen::Vector2d> pos = std::vector<Eigen::Vector2d>(4),
                               off = {{0, 0}, {0.3, 0}, {-0.15, 0.26}, {-0.15, -0.26}};
  std::vector<double> rd = std::vector<double>(4);
  GaussianStream g{1};
  void Fill(int k) {
    const Eigen::Vector2d c(1.5 + 0.005 * k, 1.5);
    for (size_t i = 0; i < 4; ++i) {
      pos[i] = c + off[i];
      rd[i] = 500 - 100 * pos[i].squaredNorm() + 20 * g.Next();
    }
  }
};

// The counter sees what it must: an Eigen dynamic matrix and a std::vector each allocate.
TEST(SteadyStateAllocations, CounterSeesEigenAndStdAllocations) {
  EXPECT_GE(AllocationsOver(1,
                            [](int) {
                              Eigen::MatrixXd m = Eigen::MatrixXd::Ones(9, 9);
                              std::vector<double> v(100, 1.0);
                              volatile double x = m.sum() + v[3];
                              (void)x;
                            }),
            2);
}

TEST(SteadyStateAllocations, CooperativeKfStepAllocatesNothing) {
  CooperativeKf kf(CooperativeKfOptions{});
  KfRig r;
  AllocationsOver(kWarmup, [&](int k) {
    r.Fill(k);
    kf.Step(r.pos, r.rd);
  });
  EXPECT_EQ(AllocationsOver(kMeasured,
                            [&](int k) {
                              r.Fill(kWarmup + k);
                              kf.Step(r.pos, r.rd);
                            }),
            0);
}

TEST(SteadyStateAllocations, FormationFusionStepWithRlsAllocatesNothing) {
  FormationFusion f(CooperativeKfOptions{}, {Term::kLap, Term::kZx, Term::kZy}, RlsOptions{});
  KfRig r;
  AllocationsOver(kWarmup, [&](int k) {
    r.Fill(k);
    f.Step(r.pos, r.rd);
  });
  EXPECT_EQ(AllocationsOver(kMeasured,
                            [&](int k) {
                              r.Fill(kWarmup + k);
                              f.Step(r.pos, r.rd);
                            }),
            0);
}

TEST(SteadyStateAllocations, RlsUpdateAllocatesNothing) {
  for (int m = 1; m <= 6; ++m) {
    const Term all[] = {Term::kLap, Term::kZx, Term::kZy, Term::kZ, Term::kZLap, Term::kGrad2};
    Rls rls(std::vector<Term>(all, all + m), RlsOptions{});
    RlsRow row;
    row.phi = ThetaVec::Ones(m);
    row.cov_phi = ThetaMat::Identity(m, m) * 1e-3;
    row.cov_phi_y = ThetaVec::Zero(m);
    row.var_y = 1.0;
    GaussianStream g(2);
    auto step = [&](int) {
      for (int i = 0; i < m; ++i) row.phi(i) = g.Next();
      row.y = row.phi.sum() * 0.01;
      rls.Update(row);
    };
    AllocationsOver(kWarmup, step);
    EXPECT_EQ(AllocationsOver(kMeasured, step), 0) << m << " terms";
  }
}

TEST(SteadyStateAllocations, ObserverStepAllocatesNothing) {
  ObserverOptions o;
  o.grid = GridGeometry::Spanning(3.5, 3.5, 71, 71);
  GlobalObserver obs(o);
  std::vector<Injection> in(1);
  in[0].center = Eigen::Vector2d(1.75, 1.75);
  in[0].z = 100;
  const std::vector<Term> terms = {Term::kLap};
  const ThetaVec th = ThetaVec::Constant(1, 0.004);
  auto step = [&](int k) {
    in[0].center.x() = 1.0 + 0.01 * k;
    obs.Step(terms, th, in);
  };
  AllocationsOver(kWarmup, step);
  EXPECT_EQ(AllocationsOver(kMeasured, step), 0);
}

}  // namespace
}  // namespace coplan
