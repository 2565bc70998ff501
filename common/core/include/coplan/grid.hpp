// Regular 2-D grid over the domain and the finite-difference model operator
// shared by the truth simulator and the global observer.
#pragma once
#include <string>
#include <vector>

#include "coplan/terms.hpp"

namespace coplan {

// Node (i, j) sits at (x0 + i*dx, y0 + j*dy); values are stored row-major, index j*nx + i.
struct GridGeometry {
  int nx = 0, ny = 0;     // nodes along x and y (>= 4 for interpolation)
  double x0 = 0, y0 = 0;  // position of node (0,0), m
  double dx = 0, dy = 0;  // spacing, m
  int size() const { return nx * ny; }
  double x(int i) const { return x0 + i * dx; }
  double y(int j) const { return y0 + j * dy; }
  // Grid of nx x ny nodes spanning [0,lx] x [0,ly] (boundary nodes on the edges).
  static GridGeometry Spanning(double lx, double ly, int nx, int ny);
  bool IsValid(std::string* error) const;
};

// Coefficients of the model operator sum_i theta_i phi_i, split into the linear
// part (fast path) and any nonlinear terms.
struct ModelOperator {
  std::vector<Term> terms;
  std::vector<double> theta;
  // Largest effective diffusivity and speed the operator implies for field
  // values up to z_abs_max (used for the explicit stability limit).
  double EffectiveDiffusivity(double z_abs_max) const;
  double EffectiveSpeed(double z_abs_max, double grad_abs_max) const;
};

// Largest explicit (forward Euler, central differences) step, s, that is stable for
// the operator on this grid, with safety factor in (0,1].
double StableExplicitStep(const GridGeometry& g, const ModelOperator& op, double z_abs_max, double grad_abs_max,
                          double safety);

// Smallest diffusivity that keeps central differences stable and non-oscillating for the
// operator's advection on this grid (cell Peclet number <= 1): |v| min(dx,dy) / 2.
double MinStableDiffusivity(const GridGeometry& g, const ModelOperator& op);

// out = op(z) at every interior node (central differences); boundary nodes get 0
// (Dirichlet: the boundary is held).
void ApplyModelOperator(const GridGeometry& g, const ModelOperator& op, const std::vector<double>& z,
                        std::vector<double>* out);

// z += dt * op(z) + dt * source at interior nodes, repeated n times. scratch is reused.
void ExplicitSteps(const GridGeometry& g, const ModelOperator& op, double dt, int n, const std::vector<double>* source,
                   std::vector<double>* z, std::vector<double>* scratch);

}  // namespace coplan
