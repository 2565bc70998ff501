#include "coplan/spline.hpp"

#include <algorithm>
#include <cmath>

namespace coplan {
namespace {

// Uniform cubic B-spline basis at u in [0,1] for coefficients k-1..k+2, and derivatives.
inline void Basis(double u, double b[4], double d1[4], double d2[4]) {
  const double u2 = u * u, u3 = u2 * u, m = 1.0 - u;
  b[0] = m * m * m / 6.0;
  b[1] = (3 * u3 - 6 * u2 + 4) / 6.0;
  b[2] = (-3 * u3 + 3 * u2 + 3 * u + 1) / 6.0;
  b[3] = u3 / 6.0;
  d1[0] = -0.5 * m * m;
  d1[1] = 1.5 * u2 - 2 * u;
  d1[2] = -1.5 * u2 + u + 0.5;
  d1[3] = 0.5 * u2;
  d2[0] = m;
  d2[1] = 3 * u - 2;
  d2[2] = -3 * u + 1;
  d2[3] = u;
}

inline void Locate(double x, double x0, double h, int n, int* cell, double* u) {
  double s = (x - x0) / h;
  s = std::min(std::max(s, 0.0), static_cast<double>(n - 1));
  int i = static_cast<int>(std::floor(s));
  if (i > n - 2) i = n - 2;
  *cell = i;
  *u = s - i;
}

}  // namespace

void FitNaturalBSpline1D(const double* f, int n, int fstride, double* c, int cstride, std::vector<double>* work) {
  // Unknowns c_0..c_{n-1} (stored at offset 1); natural ends give c_0 = f_0, c_{n-1} = f_{n-1},
  // ghosts c_{-1} = 2c_0 - c_1 and c_n = 2c_{n-1} - c_{n-2}.
  work->resize(static_cast<size_t>(n));
  double* cp = work->data();  // modified super-diagonal
  auto C = [&](int k) -> double& { return c[(k + 1) * cstride]; };
  C(0) = f[0];
  C(n - 1) = f[(n - 1) * fstride];
  // Thomas algorithm on rows k = 1..n-2: c_{k-1} + 4 c_k + c_{k+1} = 6 f_k.
  double prev_c = 0.0;
  for (int k = 1; k <= n - 2; ++k) {
    double rhs = 6.0 * f[k * fstride];
    if (k == 1) rhs -= C(0);
    if (k == n - 2) rhs -= C(n - 1);
    const double denom = 4.0 - (k > 1 ? prev_c : 0.0);
    const double sup = (k < n - 2) ? 1.0 / denom : 0.0;
    const double d = (rhs - (k > 1 ? C(k - 1) : 0.0)) / denom;
    cp[k] = sup;
    C(k) = d;
    prev_c = sup;
  }
  for (int k = n - 3; k >= 1; --k) C(k) -= cp[k] * C(k + 1);
  C(-1) = 2 * C(0) - C(1);
  C(n) = 2 * C(n - 1) - C(n - 2);
}

void BSpline2D::Fit(const GridGeometry& g, const std::vector<double>& values) {
  g_ = g;
  view_ = nullptr;
  owner_.reset();
  cx_ = g.nx + 2;
  const int cy = g.ny + 2;
  c_.assign(static_cast<size_t>(cx_) * cy, 0.0);
  // Rows first (along x), into coefficient rows 1..ny.
  for (int j = 0; j < g.ny; ++j)
    FitNaturalBSpline1D(values.data() + j * g.nx, g.nx, 1, c_.data() + (j + 1) * cx_, 1, &work_);
  // Then columns (along y), in place over the x-coefficients (including ghost columns).
  std::vector<double> col(static_cast<size_t>(g.ny));
  for (int i = 0; i < cx_; ++i) {
    for (int j = 0; j < g.ny; ++j) col[j] = c_[(j + 1) * cx_ + i];
    FitNaturalBSpline1D(col.data(), g.ny, 1, c_.data() + i, cx_, &work_);
  }
}

void BSpline2D::View(const GridGeometry& g, std::shared_ptr<const double> owner, const double* coefficients) {
  g_ = g;
  cx_ = g.nx + 2;
  c_.clear();
  owner_ = std::move(owner);
  view_ = coefficients;
}

FieldSample BSpline2D::Eval(double x, double y) const {
  int i, j;
  double u, v;
  Locate(x, g_.x0, g_.dx, g_.nx, &i, &u);
  Locate(y, g_.y0, g_.dy, g_.ny, &j, &v);
  double bx[4], dx1[4], dx2[4], by[4], dy1[4], dy2[4];
  Basis(u, bx, dx1, dx2);
  Basis(v, by, dy1, dy2);
  FieldSample s;
  const double* c = coefficients();
  // Coefficient of node k sits at index k+1; cell i uses nodes i-1..i+2 -> indices i..i+3.
  for (int b = 0; b < 4; ++b) {
    const double* row = c + (j + b) * cx_ + i;
    double r0 = 0, r1 = 0, r2 = 0;
    for (int a = 0; a < 4; ++a) {
      r0 += bx[a] * row[a];
      r1 += dx1[a] * row[a];
      r2 += dx2[a] * row[a];
    }
    s.z += by[b] * r0;
    s.zx += by[b] * r1;
    s.zxx += by[b] * r2;
    s.zy += dy1[b] * r0;
    s.zxy += dy1[b] * r1;
    s.zyy += dy2[b] * r0;
  }
  s.zx /= g_.dx;
  s.zy /= g_.dy;
  s.zxx /= g_.dx * g_.dx;
  s.zyy /= g_.dy * g_.dy;
  s.zxy /= g_.dx * g_.dy;
  return s;
}

void CatmullRomWeights(double t, double w[4], double dw[4]) {
  const double t2 = t * t, t3 = t2 * t;
  w[0] = 0.5 * (-t3 + 2 * t2 - t);
  w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
  w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
  w[3] = 0.5 * (t3 - t2);
  if (!dw) return;
  dw[0] = 0.5 * (-3 * t2 + 4 * t - 1);
  dw[1] = 0.5 * (9 * t2 - 10 * t);
  dw[2] = 0.5 * (-9 * t2 + 8 * t + 1);
  dw[3] = 0.5 * (3 * t2 - 2 * t);
}

FieldSample CatmullRomProbe(const GridGeometry& g, const std::vector<double>& values, double x, double y) {
  int i, j;
  double u, v;
  Locate(x, g.x0, g.dx, g.nx, &i, &u);
  Locate(y, g.y0, g.dy, g.ny, &j, &v);
  auto at = [&](int a, int b) {
    a = std::min(std::max(a, 0), g.nx - 1);
    b = std::min(std::max(b, 0), g.ny - 1);
    return values[static_cast<size_t>(b) * g.nx + a];
  };
  double wx[4], dwx[4], wy[4], dwy[4];
  CatmullRomWeights(u, wx, dwx);
  CatmullRomWeights(v, wy, dwy);
  FieldSample s;
  for (int b = 0; b < 4; ++b) {
    double r0 = 0, r1 = 0;
    for (int a = 0; a < 4; ++a) {
      const double f = at(i - 1 + a, j - 1 + b);
      r0 += wx[a] * f;
      r1 += dwx[a] * f;
    }
    s.z += wy[b] * r0;
    s.zx += wy[b] * r1;
    s.zy += dwy[b] * r0;
  }
  s.zx /= g.dx;
  s.zy /= g.dy;
  return s;
}

CatmullRomStencil::CatmullRomStencil(const GridGeometry& g, double x, double y) {
  int i, j;
  double u, v;
  Locate(x, g.x0, g.dx, g.nx, &i, &u);
  Locate(y, g.y0, g.dy, g.ny, &j, &v);
  double wx[4], wy[4];
  CatmullRomWeights(u, wx);
  CatmullRomWeights(v, wy);
  for (int b = 0; b < 4; ++b)
    for (int a = 0; a < 4; ++a) {
      const int ii = std::min(std::max(i - 1 + a, 0), g.nx - 1), jj = std::min(std::max(j - 1 + b, 0), g.ny - 1);
      node[4 * b + a] = jj * g.nx + ii;
      w[4 * b + a] = wx[a] * wy[b];
    }
}

double CatmullRomStencil::Of(const std::vector<double>& values) const {
  double z = 0;
  for (int k = 0; k < 16; ++k) z += w[k] * values[static_cast<size_t>(node[k])];
  return z;
}

}  // namespace coplan
