#include "coplan/exact_field.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace coplan {
namespace {

// The series' own error: ExactFieldOptions::truncation (1e-7 of the peak) plus the trapezoid's and
// the rotations' rounding; 1e-6 of the peak leaves a factor 10 for them.
constexpr double kSeriesRel = 1e-6;

ExactFieldOptions BigBox() {  // walls 4 m from the centre: the free-space solution holds there to 1e-12
  ExactFieldOptions o;
  o.lx_m = o.ly_m = 8.0;
  o.diffusivity_m2_s = 0.004;
  return o;
}

TEST(ExactField, EqualsTheFreeSpacePuffWhileTheWallsAreFar) {
  ExactFieldOptions o = BigBox();
  o.vx_m_s = 0.002;
  o.vy_m_s = -0.001;
  o.decay_1_s = 0.001;
  o.releases.push_back({8000.0, 4.0, 4.1, 0.25});
  ExactField exact(o);
  PuffOptions p;
  p.x0_m = 4.0;
  p.y0_m = 4.1;
  p.sigma_m = 0.25;
  p.diffusivity_m2_s = o.diffusivity_m2_s;
  p.vx_m_s = o.vx_m_s;
  p.vy_m_s = o.vy_m_s;
  p.decay_1_s = o.decay_1_s;
  AnalyticPuff puff(p);
  for (double t : {0.0, 7.5, 40.0}) {
    const double peak = puff.Sample(4.0 + p.vx_m_s * t, 4.1 + p.vy_m_s * t, t).z;
    for (double d : {0.0, 0.13, -0.4, 0.7}) {
      const double x = 4.0 + d, y = 4.1 - 0.6 * d;
      const FieldSample e = exact.Sample(x, y, t), q = puff.Sample(x, y, t);
      EXPECT_NEAR(e.z, q.z, kSeriesRel * peak) << "t " << t << " d " << d;
      // Derivatives: each carries a factor k <= k_cut ~ 23 / m of the series' terms.
      const double s2 = p.sigma_m * p.sigma_m + 2 * p.diffusivity_m2_s * t;
      EXPECT_NEAR(e.zx, q.zx, kSeriesRel * 30 * peak / std::sqrt(s2));
      EXPECT_NEAR(e.zxy, q.zxy, kSeriesRel * 1000 * peak / s2);
      EXPECT_NEAR(e.lap(), q.lap(), kSeriesRel * 1000 * peak / s2);
    }
  }
  // The grid, two matrix products, gives the points' values.
  const GridGeometry g = GridGeometry::Spanning(8.0, 8.0, 33, 33);
  std::vector<double> grid;
  exact.SampleGrid(g, 40.0, &grid);
  for (int j : {0, 16, 17})
    for (int i : {0, 15, 16, 32})
      EXPECT_NEAR(grid[static_cast<size_t>(j) * g.nx + i], exact.Sample(g.x(i), g.y(j), 40.0).z, 1e-9);
}

// A continuous source as the time integral of puffs, each of amplitude q dtau (free space, walls
// far), integrated by composite Simpson over the source's on time.
double IntegralOfPuffs(const ExactFieldOptions& o, const ContinuousSource& q, double x, double y, double t) {
  const double t1 = std::min(t, q.t_end_s);
  if (t1 <= q.t_start_s) return 0.0;
  const int n = 4000;  // Simpson: error ~ (dt)^4 f'''' : below 1e-9 of the integral here
  const double h = (t1 - q.t_start_s) / n;
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    const double tau = q.t_start_s + i * h, age = t - tau;
    const double s2 = q.sigma_m * q.sigma_m + 2 * o.diffusivity_m2_s * age;
    const double dx = x - q.x_m - o.vx_m_s * age, dy = y - q.y_m - o.vy_m_s * age;
    const double puff = q.sigma_m * q.sigma_m / s2 * std::exp(-(dx * dx + dy * dy) / (2 * s2) - o.decay_1_s * age);
    sum += (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2)) * puff;
  }
  return q.rate_per_s * sum * h / 3;
}

TEST(ExactField, AContinuousSourceIsTheTimeIntegralOfPuffs) {
  ExactFieldOptions o = BigBox();
  o.vx_m_s = 0.0015;
  o.vy_m_s = 0.001;
  o.decay_1_s = 0.0005;
  ContinuousSource q;
  q.rate_per_s = 150.0;
  q.x_m = 3.9;
  q.y_m = 4.2;
  q.sigma_m = 0.1;
  q.t_start_s = 20.0;
  q.t_end_s = 90.0;  // on, then off: the plume lives on after the source stops
  o.sources.push_back(q);
  ExactField exact(o);
  EXPECT_EQ(exact.Sample(3.9, 4.2, 19.0).z, 0.0);  // nothing before it starts
  for (double t : {25.0, 60.0, 120.0}) {
    const double peak = IntegralOfPuffs(o, q, 3.9 + 0.0015 * (t - 20) / 2, 4.2 + 0.001 * (t - 20) / 2, t);
    for (double d : {0.0, 0.08, -0.3}) {
      const double x = 3.9 + d, y = 4.2 + 0.5 * d;
      EXPECT_NEAR(exact.Sample(x, y, t).z, IntegralOfPuffs(o, q, x, y, t), kSeriesRel * peak)
          << "t " << t << " d " << d;
    }
  }
}

TEST(ExactField, SolvesThePdeAndHoldsTheWalls) {
  ExactFieldOptions o;  // 3.5 m box: the plume reaches the walls
  o.diffusivity_m2_s = 0.003;
  o.vx_m_s = 0.004;
  o.vy_m_s = -0.002;
  o.decay_1_s = 0.002;
  o.ambient = 0.0;
  o.releases.push_back({5000.0, 1.0, 2.4, 0.3});
  ContinuousSource q;
  q.rate_per_s = 80.0;
  q.x_m = 2.5;
  q.y_m = 1.0;
  q.sigma_m = 0.15;
  o.sources.push_back(q);
  ExactField f(o);
  const double t = 150.0, dt = 1e-2;
  for (double x : {0.7, 1.9, 2.6})
    for (double y : {0.9, 2.0}) {
      const FieldSample s = f.Sample(x, y, t);
      const double zt = (f.Sample(x, y, t + dt).z - f.Sample(x, y, t - dt).z) / (2 * dt);
      const double dq = std::hypot(x - q.x_m, y - q.y_m);
      const double src = q.rate_per_s * std::exp(-dq * dq / (2 * q.sigma_m * q.sigma_m));
      const double rhs = o.diffusivity_m2_s * s.lap() - o.vx_m_s * s.zx - o.vy_m_s * s.zy - o.decay_1_s * s.z + src;
      // Central difference in t: error dt^2 z_ttt / 6 ~ 1e-4 z_t here; 1e-3 of the terms' size.
      const double scale = std::abs(src) + std::abs(o.diffusivity_m2_s * s.lap()) + std::abs(o.vx_m_s * s.zx) + 1.0;
      EXPECT_NEAR(zt, rhs, 1e-3 * scale) << x << ", " << y;
    }
  for (double s : {0.0, 0.8, 2.9, 3.5}) {
    EXPECT_NEAR(f.Sample(0.0, s, t).z, 0.0, 1e-9);
    EXPECT_NEAR(f.Sample(3.5, s, t).z, 0.0, 1e-9);
    EXPECT_NEAR(f.Sample(s, 0.0, t).z, 0.0, 1e-9);
    EXPECT_NEAR(f.Sample(s, 3.5, t).z, 0.0, 1e-9);
  }
}

TEST(ExactField, SaysWhereItDoesNotApply) {
  std::string why;
  ExactFieldOptions o;
  o.releases.push_back({100.0, 1.0, 1.0, 0.25});
  EXPECT_TRUE(o.Applies(&why)) << why;
  o.diffusivity_m2_s = 0;
  EXPECT_FALSE(o.Applies(&why));
  EXPECT_NE(why.find("D > 0"), std::string::npos) << why;
  o.diffusivity_m2_s = 1e-5;
  o.vx_m_s = 0.001;  // |v| L / 2D = 175
  EXPECT_FALSE(o.Applies(&why));
  EXPECT_NE(why.find("advection"), std::string::npos) << why;
  o = ExactFieldOptions{};
  o.releases.push_back({100.0, 1.0, 1.0, 0.001});
  EXPECT_FALSE(o.Applies(&why));
  EXPECT_NE(why.find("sine modes"), std::string::npos) << why;
  o = ExactFieldOptions{};
  o.ambient = 400;
  o.decay_1_s = 0.01;
  EXPECT_FALSE(o.Applies(&why));
  EXPECT_NE(why.find("ambient"), std::string::npos) << why;
}

}  // namespace
}  // namespace coplan
