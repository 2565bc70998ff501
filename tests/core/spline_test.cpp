#include "coplan/spline.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace coplan {
namespace {

// A smooth test field with known derivatives.
double F(double x, double y) { return std::sin(1.3 * x) * std::cos(0.9 * y) + 0.2 * x * y; }
double Fxx(double x, double y) { return -1.69 * std::sin(1.3 * x) * std::cos(0.9 * y); }
double Fyy(double x, double y) { return -0.81 * std::sin(1.3 * x) * std::cos(0.9 * y); }

TEST(BSpline2D, InterpolatesNodesAndHasAccurateCurvature) {
  const GridGeometry g = GridGeometry::Spanning(3.5, 3.5, 71, 71);
  std::vector<double> v(g.size());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) v[j * g.nx + i] = F(g.x(i), g.y(j));
  BSpline2D s;
  s.Fit(g, v);
  // Node values are reproduced to round-off.
  constexpr double kNodeTol = 1e-12;
  for (int j = 0; j < g.ny; j += 7)
    for (int i = 0; i < g.nx; i += 7) EXPECT_NEAR(s.Eval(g.x(i), g.y(j)).z, v[j * g.nx + i], kNodeTol);
  // Second derivatives between nodes, away from the natural ends: cubic splines converge as h^2
  // in the second derivative; h = 0.05, |f''''| <= 3 -> about 1e-2 absolute.
  constexpr double kLapTol = 2e-2;
  for (double x = 0.6; x < 2.9; x += 0.37) {
    for (double y = 0.6; y < 2.9; y += 0.41) {
      const FieldSample p = s.Eval(x, y);
      EXPECT_NEAR(p.lap(), Fxx(x, y) + Fyy(x, y), kLapTol) << x << "," << y;
    }
  }
}

TEST(BSpline2D, IsC2AcrossCellBoundaries) {
  const GridGeometry g = GridGeometry::Spanning(1.0, 1.0, 11, 11);
  std::vector<double> v(g.size());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      v[j * g.nx + i] = std::exp(-((g.x(i) - 0.5) * (g.x(i) - 0.5) + (g.y(j) - 0.4) * (g.y(j) - 0.4)) / 0.05);
  BSpline2D s;
  s.Fit(g, v);
  // The second derivative just left and right of a knot agrees to O(eps) (a bilinear or
  // Catmull-Rom interpolant jumps here).
  constexpr double kJumpTol = 1e-5;
  const double xk = 0.5, eps = 1e-9;
  const FieldSample l = s.Eval(xk - eps, 0.43), r = s.Eval(xk + eps, 0.43);
  EXPECT_NEAR(l.zxx, r.zxx, kJumpTol * std::max(1.0, std::abs(l.zxx)));
}

TEST(CatmullRomProbe, ValueAndGradientOfALinearFieldAreExact) {
  const GridGeometry g = GridGeometry::Spanning(2.0, 2.0, 21, 21);
  std::vector<double> v(g.size());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) v[j * g.nx + i] = 3.0 + 2.0 * g.x(i) - 1.5 * g.y(j);
  constexpr double kTol = 1e-12;
  const FieldSample p = CatmullRomProbe(g, v, 0.73, 1.21);
  EXPECT_NEAR(p.z, 3.0 + 2.0 * 0.73 - 1.5 * 1.21, kTol);
  EXPECT_NEAR(p.zx, 2.0, kTol);
  EXPECT_NEAR(p.zy, -1.5, kTol);
}

}  // namespace
}  // namespace coplan
