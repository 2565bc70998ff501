#include "coplan/field_source.hpp"

#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

namespace coplan {
namespace {

TEST(AnalyticPuff, DerivativesMatchFiniteDifferencesAndSatisfyThePde) {
  PuffOptions o;
  o.vx_m_s = 0.003;
  o.vy_m_s = -0.002;
  o.decay_1_s = 0.001;
  AnalyticPuff p(o);
  const double x = 1.45, y = 1.9, t = 40.0, h = 1e-4;
  const FieldSample s = p.Sample(x, y, t);
  // h = 1e-4 on a field of scale 0.5 m: relative truncation ~ (h/0.5)^2 = 4e-8.
  constexpr double kRel = 1e-5;
  auto z = [&](double a, double b, double c) { return p.Sample(a, b, c).z; };
  EXPECT_NEAR(s.zx, (z(x + h, y, t) - z(x - h, y, t)) / (2 * h), kRel * std::abs(s.zx) + 1e-6);
  EXPECT_NEAR(s.zxx, (z(x + h, y, t) - 2 * s.z + z(x - h, y, t)) / (h * h), kRel * 100 * std::abs(s.zxx) + 1e-3);
  // dz/dt = D lap z - v.grad z - lambda z (the puff is an exact solution).
  const double dt = 1e-3;
  const double zt = (z(x, y, t + dt) - z(x, y, t - dt)) / (2 * dt);
  const double rhs = o.diffusivity_m2_s * s.lap() - o.vx_m_s * s.zx - o.vy_m_s * s.zy - o.decay_1_s * s.z;
  EXPECT_NEAR(zt, rhs, 1e-4 * std::abs(rhs) + 1e-6);
}

TEST(PdeField, MatchesTheAnalyticPuffWhileFarFromTheBoundary) {
  // Release in the middle of a big domain: until the plume reaches the walls, the Dirichlet
  // problem and the free-space solution agree up to discretisation error.
  PdeFieldOptions o;
  o.lx_m = o.ly_m = 4.0;
  o.nx = o.ny = 161;
  o.release_x_m = o.release_y_m = 2.0;
  o.release_sigma_m = 0.25;
  o.vx_m_s = 0.002;
  PdeField pde(o);
  PuffOptions a;
  a.x0_m = a.y0_m = 2.0;
  a.sigma_m = 0.25;
  a.vx_m_s = 0.002;
  a.diffusivity_m2_s = o.diffusivity_m2_s;
  AnalyticPuff puff(a);
  // dx = 0.025 m: second-order FD error ~ (dx/sigma)^2/12 ~ 1e-3 of the peak, ~1 % of lap.
  constexpr double kValueRel = 3e-3, kLapRel = 3e-2;
  const double t = 30.0;
  const double peak = puff.Sample(2.0 + 0.002 * t, 2.0, t).z;
  for (double dx : {0.0, 0.2, -0.35}) {
    const FieldSample p = pde.Sample(2.06 + dx, 2.0 + 0.5 * dx, t);
    const FieldSample q = puff.Sample(2.06 + dx, 2.0 + 0.5 * dx, t);
    EXPECT_NEAR(p.z, q.z, kValueRel * peak);
    EXPECT_NEAR(p.lap(), q.lap(), kLapRel * std::abs(puff.Sample(2.06, 2.0, t).lap()));
  }
  // Between snapshots the time interpolation is smooth and bounded by its neighbours' trend.
  const double mid = pde.Sample(2.06, 2.0, t + 0.5).z;
  EXPECT_LT(mid, pde.Sample(2.06, 2.0, t).z);
  EXPECT_GT(mid, pde.Sample(2.06, 2.0, t + 1.0).z);
  EXPECT_GT(pde.substeps_per_output(), 1);  // the stable step is shorter than ts here
}

TEST(PdeField, ContinuousSourceAddsMass) {
  PdeFieldOptions o;
  o.release_amplitude = 0.0;
  o.source.rate_per_s = 10.0;
  o.source.x_m = o.source.y_m = 1.75;
  o.source.sigma_m = 0.1;
  o.source.t_end_s = 20.0;
  PdeField f(o);
  EXPECT_DOUBLE_EQ(f.Sample(1.75, 1.75, 0.0).z, 0.0);
  const double z20 = f.Sample(1.75, 1.75, 20.0).z;
  EXPECT_GT(z20, 10.0);                          // ~rate * t reduced by diffusion
  EXPECT_LT(f.Sample(1.75, 1.75, 40.0).z, z20);  // switched off: it spreads and falls
}

// Several sources are the sum of each alone (the equation is linear; the field starts empty).
TEST(PdeField, SeveralSourcesAreTheSumOfEachAlone) {
  PdeFieldOptions both;
  both.nx = both.ny = 61;
  both.release_amplitude = 0.0;
  both.source = {40.0, 1.2, 1.4, 0.15, 5.0, 30.0};
  both.more_sources = {{25.0, 2.3, 2.0, 0.1, 12.0, 1e300}, {25.0, 2.3, 2.0, 0.1, 45.0, 1e300}};  // one restarts
  PdeFieldOptions first = both, second = both, third = both;
  first.more_sources.clear();
  second.source.rate_per_s = 0;
  second.more_sources = {both.more_sources[0]};
  third.source.rate_per_s = 0;
  third.more_sources = {both.more_sources[1]};
  PdeField f(both), a(first), b(second), c(third);
  for (double t : {8.0, 20.0, 50.0})
    for (double x : {1.2, 2.3, 1.8}) {
      const double sum = a.Sample(x, 1.7, t).z + b.Sample(x, 1.7, t).z + c.Sample(x, 1.7, t).z;
      EXPECT_NEAR(f.Sample(x, 1.7, t).z, sum, 1e-9 * (1 + std::abs(sum))) << "t " << t << " x " << x;  // rounding
    }
}

// A wind that turns at t1 carries a puff along both legs: far from the walls, the free-space puff
// released at the place the first leg ends, drifting with the second v, with the spread it has.
TEST(PdeField, AWindThatTurnsCarriesThePuffAlongBothLegs) {
  PdeFieldOptions o;
  o.lx_m = o.ly_m = 4.0;
  o.nx = o.ny = 161;
  o.release_x_m = 1.6;
  o.release_y_m = 2.0;
  o.vx_m_s = 0.004;  // east for 25 s, then north
  o.wind = {{25.0, 0.0, 0.004}};
  PdeField pde(o);
  const double t = 50.0, t1 = 25.0;
  PuffOptions a;  // from t1 on: released at the first leg's end with the spread of t1
  a.x0_m = 1.6 + 0.004 * t1;
  a.y0_m = 2.0;
  a.sigma_m = std::sqrt(0.25 * 0.25 + 2 * o.diffusivity_m2_s * t1);
  a.amplitude = o.release_amplitude * 0.25 * 0.25 / (a.sigma_m * a.sigma_m);
  a.vy_m_s = 0.004;
  a.diffusivity_m2_s = o.diffusivity_m2_s;
  AnalyticPuff puff(a);
  const double peak = puff.Sample(a.x0_m, 2.0 + 0.004 * (t - t1), t - t1).z;
  // dx = 0.025 m: the FD's error ~1e-3 of the peak, as for one leg.
  constexpr double kValueRel = 3e-3;
  for (double d : {0.0, 0.15, -0.3})
    EXPECT_NEAR(pde.Sample(a.x0_m + d, 2.1 + d, t).z, puff.Sample(a.x0_m + d, 2.1 + d, t - t1).z, kValueRel * peak)
        << d;
  // Had it not turned, the plume's centre would lie 0.1 m further east: the field there is lower.
  EXPECT_GT(pde.Sample(a.x0_m, 2.1, t).z, pde.Sample(a.x0_m + 0.1, 2.0, t).z);
}

TEST(PdeField, AskingForThePastReplaysDeterministically) {
  PdeFieldOptions o;
  o.nx = o.ny = 41;
  PdeField f(o);
  const double a = f.Sample(1.3, 2.0, 3.0).z;
  f.Sample(1.3, 2.0, 30.0);
  EXPECT_EQ(f.Sample(1.3, 2.0, 3.0).z, a);
}

// Shared truth: a PdeField reading another's frames gives the same bits at snapshot
// times, between them (Catmull-Rom over four frames), past the last frame (it simulates on from
// it), on the aligned grid path, and when asked for the past.
TEST(PdeField, FramesOfAnotherSimulationGiveTheSameBits) {
  PdeFieldOptions o;
  o.nx = o.ny = 41;
  o.vx_m_s = 0.002;
  o.source.rate_per_s = 50.0;
  o.source.x_m = 2.0;
  o.source.y_m = 1.0;
  o.source.t_end_s = 6.0;
  constexpr int kFrames = 8;
  const size_t frame = PdeFrames::FrameSize(o.nx, o.ny);
  auto storage = std::make_shared<std::vector<double>>(kFrames * frame);
  PdeField writer(o);
  for (int n = 0; n < kFrames; ++n) writer.WriteFrame(n, storage->data() + n * frame);
  PdeFrames frames;
  frames.count = kFrames;
  frames.data = std::shared_ptr<const double>(storage, storage->data());

  PdeField simulated(o), shared(o);
  shared.UseFrames(frames);
  const GridGeometry grid = GridGeometry::Spanning(o.lx_m, o.ly_m, 21, 21);  // every other simulation node
  std::vector<double> a, b;
  for (const double t : {0.0, 1.0, 2.5, 5.0, 6.75, 7.0, 9.0, 12.3, 3.0}) {  // past the frames, then back
    const FieldSample s = simulated.Sample(1.3, 2.0, t), r = shared.Sample(1.3, 2.0, t);
    EXPECT_EQ(s.z, r.z) << "t = " << t;
    EXPECT_EQ(s.zx, r.zx) << "t = " << t;
    EXPECT_EQ(s.zyy, r.zyy) << "t = " << t;
    simulated.SampleGrid(grid, std::floor(t), &a);
    shared.SampleGrid(grid, std::floor(t), &b);
    EXPECT_EQ(a, b) << "t = " << t;
  }
  // The frames are what the simulation holds: a changed frame changes the sample (the reader uses them).
  (*storage)[3 * frame + 20 * 41 + 20] += 1.0;
  PdeField altered(o);
  altered.UseFrames(frames);
  simulated.SampleGrid(grid, 3.0, &a);
  altered.SampleGrid(grid, 3.0, &b);
  EXPECT_NE(a, b);
}

}  // namespace
}  // namespace coplan
