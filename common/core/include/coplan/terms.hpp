// Term library of the parametrised PDE model (You & Wu, eq. 4):
//   z(r,k+1) = z(r,k) + sum_i theta_i * ts * phi_i(z, grad z, lap z)
// Each phi_i is a named monomial of the local state (z, z_x, z_y, lap z).
#pragma once
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace coplan {

// At most this many terms in one model: fixed-capacity Eigen types never touch the heap.
constexpr int kMaxTerms = 8;
using ThetaVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxTerms, 1>;
using ThetaMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTerms, kMaxTerms>;

// Local differential state at one point and time.
struct LocalState {
  double z = 0.0;    // field value, field units (e.g. ppm)
  double zx = 0.0;   // dz/dx, units/m
  double zy = 0.0;   // dz/dy, units/m
  double lap = 0.0;  // d2z/dx2 + d2z/dy2, units/m^2
};

enum class Term {
  kLap,    // "lap"    : lap z            (theta = D, m^2/s)
  kZx,     // "z_x"    : dz/dx            (theta = -v_x, m/s)
  kZy,     // "z_y"    : dz/dy            (theta = -v_y, m/s)
  kZ,      // "z"      : z                (theta = -lambda, 1/s)
  kZLap,   // "z*lap"  : z * lap z        (concentration-dependent diffusion)
  kGrad2,  // "grad2"  : |grad z|^2
  kZ2,     // "z^2"    : z^2              (quadratic reaction)
};

// All names the library knows, in a fixed order (for messages).
const std::vector<std::string>& TermNames();
// Parses a term name; returns false for an unknown name.
bool ParseTerm(const std::string& name, Term* term);
std::string TermName(Term term);

// phi(term) at s.
double EvalTerm(Term term, const LocalState& s);
// d phi / d(z, z_x, z_y, lap) at s.
std::array<double, 4> TermJacobian(Term term, const LocalState& s);
// True when phi is linear in (z, z_x, z_y, lap).
bool TermIsLinear(Term term);

// sum_i theta_i * phi_i(s)
double EvalModel(const std::vector<Term>& terms, const double* theta, const LocalState& s);

}  // namespace coplan
