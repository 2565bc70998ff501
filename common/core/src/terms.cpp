#include "coplan/terms.hpp"

namespace coplan {

const std::vector<std::string>& TermNames() {
  static const std::vector<std::string> names = {"lap", "z_x", "z_y", "z", "z*lap", "grad2", "z^2"};
  return names;
}

bool ParseTerm(const std::string& name, Term* term) {
  static const Term order[] = {Term::kLap, Term::kZx, Term::kZy, Term::kZ, Term::kZLap, Term::kGrad2, Term::kZ2};
  const auto& names = TermNames();
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) {
      *term = order[i];
      return true;
    }
  }
  return false;
}

std::string TermName(Term term) { return TermNames()[static_cast<size_t>(term)]; }

double EvalTerm(Term term, const LocalState& s) {
  switch (term) {
    case Term::kLap:
      return s.lap;
    case Term::kZx:
      return s.zx;
    case Term::kZy:
      return s.zy;
    case Term::kZ:
      return s.z;
    case Term::kZLap:
      return s.z * s.lap;
    case Term::kGrad2:
      return s.zx * s.zx + s.zy * s.zy;
    case Term::kZ2:
      return s.z * s.z;
  }
  return 0.0;
}

std::array<double, 4> TermJacobian(Term term, const LocalState& s) {
  switch (term) {
    case Term::kLap:
      return {0, 0, 0, 1};
    case Term::kZx:
      return {0, 1, 0, 0};
    case Term::kZy:
      return {0, 0, 1, 0};
    case Term::kZ:
      return {1, 0, 0, 0};
    case Term::kZLap:
      return {s.lap, 0, 0, s.z};
    case Term::kGrad2:
      return {0, 2 * s.zx, 2 * s.zy, 0};
    case Term::kZ2:
      return {2 * s.z, 0, 0, 0};
  }
  return {0, 0, 0, 0};
}

bool TermIsLinear(Term term) {
  return term == Term::kLap || term == Term::kZx || term == Term::kZy || term == Term::kZ;
}

double EvalModel(const std::vector<Term>& terms, const double* theta, const LocalState& s) {
  double f = 0.0;
  for (size_t i = 0; i < terms.size(); ++i) f += theta[i] * EvalTerm(terms[i], s);
  return f;
}

}  // namespace coplan
