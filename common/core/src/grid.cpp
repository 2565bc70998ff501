#include "coplan/grid.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace coplan {

GridGeometry GridGeometry::Spanning(double lx, double ly, int nx, int ny) {
  GridGeometry g;
  g.nx = nx;
  g.ny = ny;
  g.dx = nx > 1 ? lx / (nx - 1) : 0.0;
  g.dy = ny > 1 ? ly / (ny - 1) : 0.0;
  return g;
}

bool GridGeometry::IsValid(std::string* error) const {
  std::ostringstream os;
  if (nx < 4 || ny < 4) os << "grid needs at least 4x4 nodes, got " << nx << "x" << ny;
  else if (!(dx > 0) || !(dy > 0)) os << "grid spacing must be positive";
  if (os.str().empty()) return true;
  if (error) *error = os.str();
  return false;
}

double ModelOperator::EffectiveDiffusivity(double z_abs_max) const {
  double d = 0.0;
  for (size_t i = 0; i < terms.size(); ++i) {
    if (terms[i] == Term::kLap) d += theta[i];
    if (terms[i] == Term::kZLap) d += std::abs(theta[i]) * z_abs_max;
  }
  return std::max(d, 0.0);
}

double ModelOperator::EffectiveSpeed(double z_abs_max, double grad_abs_max) const {
  double vx = 0.0, vy = 0.0;
  for (size_t i = 0; i < terms.size(); ++i) {
    if (terms[i] == Term::kZx) vx += std::abs(theta[i]);
    if (terms[i] == Term::kZy) vy += std::abs(theta[i]);
    if (terms[i] == Term::kGrad2) {
      vx += 2 * std::abs(theta[i]) * grad_abs_max;
      vy += 2 * std::abs(theta[i]) * grad_abs_max;
    }
  }
  return std::hypot(vx, vy);
}

double StableExplicitStep(const GridGeometry& g, const ModelOperator& op, double z_abs_max, double grad_abs_max,
                          double safety) {
  const double d = op.EffectiveDiffusivity(z_abs_max);
  double limit = 1e300;
  // FTCS diffusion: D dt (1/dx^2 + 1/dy^2) <= 1/2.
  if (d > 0) limit = std::min(limit, 0.5 / (d * (1.0 / (g.dx * g.dx) + 1.0 / (g.dy * g.dy))));
  // Central advection with diffusion: dt <= 2 D / |v|^2 (von Neumann), and a CFL bound.
  // (Callers keep D >= |v| h / 2, see MinStableDiffusivity; with D = 0 FTCS advection is unstable.)
  const double v = op.EffectiveSpeed(z_abs_max, grad_abs_max);
  if (v > 0) {
    limit = std::min(limit, std::min(g.dx, g.dy) / v);
    if (d > 0) limit = std::min(limit, 2.0 * d / (v * v));
  }
  // Reaction terms: |lambda| dt <= 1.
  double r = 0.0;
  for (size_t i = 0; i < op.terms.size(); ++i) {
    if (op.terms[i] == Term::kZ) r += std::abs(op.theta[i]);
    if (op.terms[i] == Term::kZ2) r += 2 * std::abs(op.theta[i]) * z_abs_max;
  }
  if (r > 0) limit = std::min(limit, 1.0 / r);
  return safety * limit;
}

namespace {

// Five-point stencil weights of the linear part of the operator, and whether nonlinear terms exist.
struct Stencil {
  double wc = 0, we = 0, ww = 0, wn = 0, ws = 0;
  bool nonlinear = false;
};

Stencil MakeStencil(const GridGeometry& g, const ModelOperator& op) {
  double c_lap = 0, c_x = 0, c_y = 0, c_z = 0;
  Stencil st;
  for (size_t i = 0; i < op.terms.size(); ++i) {
    switch (op.terms[i]) {
      case Term::kLap:
        c_lap += op.theta[i];
        break;
      case Term::kZx:
        c_x += op.theta[i];
        break;
      case Term::kZy:
        c_y += op.theta[i];
        break;
      case Term::kZ:
        c_z += op.theta[i];
        break;
      default:
        st.nonlinear = true;
    }
  }
  const double ix2 = 1.0 / (g.dx * g.dx), iy2 = 1.0 / (g.dy * g.dy);
  const double i2x = 0.5 / g.dx, i2y = 0.5 / g.dy;
  st.wc = c_z - 2 * c_lap * (ix2 + iy2);
  st.we = c_lap * ix2 + c_x * i2x;
  st.ww = c_lap * ix2 - c_x * i2x;
  st.wn = c_lap * iy2 + c_y * i2y;
  st.ws = c_lap * iy2 - c_y * i2y;
  return st;
}

// Nonlinear part of the operator at interior node c (central differences).
double NonlinearPart(const GridGeometry& g, const ModelOperator& op, const double* zp, int c) {
  const int nx = g.nx;
  LocalState s;
  s.z = zp[c];
  s.zx = (zp[c + 1] - zp[c - 1]) * (0.5 / g.dx);
  s.zy = (zp[c + nx] - zp[c - nx]) * (0.5 / g.dy);
  s.lap = (zp[c + 1] - 2 * zp[c] + zp[c - 1]) / (g.dx * g.dx) + (zp[c + nx] - 2 * zp[c] + zp[c - nx]) / (g.dy * g.dy);
  double f = 0.0;
  for (size_t t = 0; t < op.terms.size(); ++t)
    if (!TermIsLinear(op.terms[t])) f += op.theta[t] * EvalTerm(op.terms[t], s);
  return f;
}

// out[c] = a * in[c] + b * (op(in)[c] + q[c]) over interior nodes.
void StencilPass(const GridGeometry& g, const ModelOperator& op, const Stencil& st, double a, double b,
                 const double* in, const double* q, double* out) {
  const int nx = g.nx, ny = g.ny;
  for (int j = 1; j < ny - 1; ++j) {
    const double* row = in + j * nx;
    const double* up = row + nx;
    const double* dn = row - nx;
    double* orow = out + j * nx;
    const double* qrow = q ? q + j * nx : nullptr;
    for (int i = 1; i < nx - 1; ++i) {
      double f = st.wc * row[i] + st.we * row[i + 1] + st.ww * row[i - 1] + st.wn * up[i] + st.ws * dn[i];
      if (qrow) f += qrow[i];
      orow[i] = a * row[i] + b * f;
    }
    if (st.nonlinear)
      for (int i = 1; i < nx - 1; ++i) orow[i] += b * NonlinearPart(g, op, in, j * nx + i);
  }
}

}  // namespace

double MinStableDiffusivity(const GridGeometry& g, const ModelOperator& op) {
  return 0.5 * op.EffectiveSpeed(0.0, 0.0) * std::min(g.dx, g.dy);
}

void ApplyModelOperator(const GridGeometry& g, const ModelOperator& op, const std::vector<double>& z,
                        std::vector<double>* out) {
  out->assign(z.size(), 0.0);
  StencilPass(g, op, MakeStencil(g, op), 0.0, 1.0, z.data(), nullptr, out->data());
}

void ExplicitSteps(const GridGeometry& g, const ModelOperator& op, double dt, int n, const std::vector<double>* source,
                   std::vector<double>* z, std::vector<double>* scratch) {
  // Ping-pong between z and scratch; boundary nodes (Dirichlet) are copied once and never written.
  if (scratch->size() != z->size()) scratch->assign(z->size(), 0.0);
  const int nx = g.nx, ny = g.ny;
  double* zp = z->data();
  double* sp = scratch->data();
  for (int i = 0; i < nx; ++i) {
    sp[i] = zp[i];
    sp[(ny - 1) * nx + i] = zp[(ny - 1) * nx + i];
  }
  for (int j = 0; j < ny; ++j) {
    sp[j * nx] = zp[j * nx];
    sp[j * nx + nx - 1] = zp[j * nx + nx - 1];
  }
  const Stencil st = MakeStencil(g, op);
  const double* q = source ? source->data() : nullptr;
  for (int s = 0; s < n; ++s) {
    StencilPass(g, op, st, 1.0, dt, z->data(), q, scratch->data());
    z->swap(*scratch);
  }
}

}  // namespace coplan
