// C2-smooth interpolation of gridded data: tensor-product natural cubic B-spline.
// (Bilinear sampling has zero curvature inside each cell and ruins Laplacian estimates.)
#pragma once
#include <memory>
#include <vector>

#include "coplan/grid.hpp"

namespace coplan {

// Value and derivatives up to second order at a point.
struct FieldSample {
  double z = 0, zx = 0, zy = 0;      // units, units/m
  double zxx = 0, zxy = 0, zyy = 0;  // units/m^2
  double lap() const { return zxx + zyy; }
};

class BSpline2D {
 public:
  // Fits interpolating coefficients (natural end conditions) to node values.
  void Fit(const GridGeometry& g, const std::vector<double>& values);
  // Value and derivatives at (x, y); points outside the grid are clamped onto it.
  FieldSample Eval(double x, double y) const;
  const GridGeometry& geometry() const { return g_; }
  // The (ny+2) x (nx+2) coefficients, ghost layer included (row-major): CoefficientCount of them.
  const double* coefficients() const { return view_ ? view_ : c_.data(); }
  // Reads, without copying, coefficients a Fit on g computed elsewhere (a shared truth's frame,
  // mapped read-only): owner keeps that memory alive as long as this spline (or a copy) is.
  void View(const GridGeometry& g, std::shared_ptr<const double> owner, const double* coefficients);
  static size_t CoefficientCount(int nx, int ny) { return static_cast<size_t>(nx + 2) * (ny + 2); }

 private:
  GridGeometry g_;
  int cx_ = 0;                    // coefficient row length (nx + 2)
  std::vector<double> c_;         // (ny+2) x (nx+2) coefficients, ghost layer included (Fit)
  const double* view_ = nullptr;  // or those of View, in owner_'s memory
  std::shared_ptr<const double> owner_;
  std::vector<double> work_;  // scratch for the tridiagonal solves
};

// Solves the interpolation system c[k-1] + 4 c[k] + c[k+1] = 6 f[k] with natural ends,
// writing n+2 coefficients (ghosts at both ends) with stride `stride`.
void FitNaturalBSpline1D(const double* f, int n, int fstride, double* c, int cstride, std::vector<double>* work);

// Catmull-Rom weights of the 4 nodes about a point at fraction t in [0,1] of its cell, and
// (if dw) their derivatives in t.
void CatmullRomWeights(double t, double w[4], double dw[4] = nullptr);

// Local bicubic (Catmull-Rom, C1) value and gradient from grid values: cheap probe of a map.
FieldSample CatmullRomProbe(const GridGeometry& g, const std::vector<double>& values, double x, double y);

// The Catmull-Rom value at (x, y) as weights of 4 x 4 grid nodes (indices clamped at the walls):
// one stencil serves every field on the same grid (a map's mean and its std).
struct CatmullRomStencil {
  CatmullRomStencil(const GridGeometry& g, double x, double y);
  double Of(const std::vector<double>& values) const;
  int node[16];
  double w[16];
};

}  // namespace coplan
