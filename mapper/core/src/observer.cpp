#include "coplan/observer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "coplan/invalid.hpp"

namespace coplan {
namespace {
// Wendland C2 kernel on [0,1]: (1-r)^4 (4r+1), K(0) = 1.
inline double Wendland(double r) {
  if (r >= 1.0) return 0.0;
  const double m = 1.0 - r;
  const double m2 = m * m;
  return m2 * m2 * (4.0 * r + 1.0);
}
}  // namespace

bool ObserverOptions::IsValid(std::string* error) const {
  std::string e;
  if (!grid.IsValid(&e)) return Invalid(error, e);
  if (!(ts_s > 0)) return Invalid(error, "ts must be > 0");
  if (substeps < 0) return Invalid(error, "substeps must be >= 0 (0 = automatic)");
  if (!(safety > 0 && safety <= 1)) return Invalid(error, "safety must be in (0, 1]");
  if (!(max_diffusivity >= 0)) return Invalid(error, "max_diffusivity must be >= 0");
  if (!(kernel_radius_m > 0)) return Invalid(error, "kernel_radius_m must be > 0");
  if (!(gain > 0 && gain <= 1)) return Invalid(error, "gain must be in (0, 1]");
  if (!SubstepsStable()) {
    return Invalid(error, "substeps = " + std::to_string(substeps) +
                              " is unstable for D up to max_diffusivity: D ts/(n dx^2) must be <= 1/4; need >= " +
                              std::to_string(GlobalObserver::RequiredSubsteps(*this, max_diffusivity)) +
                              " (or 0 = automatic)");
  }
  return true;
}

bool ObserverOptions::SubstepsStable() const {
  if (substeps <= 0) return true;  // automatic
  // The bound needs a valid grid and step; IsValid's other rules report those.
  if (!grid.IsValid(nullptr) || !(ts_s > 0) || !(max_diffusivity >= 0)) return true;
  return substeps >= GlobalObserver::RequiredSubsteps(*this, max_diffusivity);
}

int GlobalObserver::RequiredSubsteps(const ObserverOptions& o, double d) {
  ModelOperator op;
  op.terms = {Term::kLap};
  op.theta = {d};
  const double dt = StableExplicitStep(o.grid, op, 0.0, 0.0, 1.0);
  return std::max(1, static_cast<int>(std::ceil(o.ts_s / dt - 1e-12)));
}

GlobalObserver::GlobalObserver(const ObserverOptions& o) : o_(o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("global observer: " + why);
  z_.assign(static_cast<size_t>(o.grid.size()), o.ambient);
  scratch_.assign(z_.size(), 0.0);
}

bool GlobalObserver::SetValues(const std::vector<double>& z) {
  if (z.size() != z_.size()) return false;
  z_ = z;
  return true;
}

FieldSample GlobalObserver::Probe(double x, double y) const { return CatmullRomProbe(o_.grid, z_, x, y); }

void GlobalObserver::Step(const std::vector<Term>& terms, const ThetaVec& theta,
                          const std::vector<Injection>& injections) {
  const GridGeometry& g = o_.grid;
  // (1) output injection through the compact kernel.
  for (const Injection& in : injections) {
    if (!in.center.allFinite() || !std::isfinite(in.z)) continue;
    const double a = o_.kernel_radius_m;
    const int i0 = std::max(1, static_cast<int>(std::floor((in.center.x() - a - g.x0) / g.dx)));
    const int i1 = std::min(g.nx - 2, static_cast<int>(std::ceil((in.center.x() + a - g.x0) / g.dx)));
    const int j0 = std::max(1, static_cast<int>(std::floor((in.center.y() - a - g.y0) / g.dy)));
    const int j1 = std::min(g.ny - 2, static_cast<int>(std::ceil((in.center.y() + a - g.y0) / g.dy)));
    const double zc = o_.taylor_injection ? 0.0 : Probe(in.center.x(), in.center.y()).z;
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const double dx = g.x(i) - in.center.x(), dy = g.y(j) - in.center.y();
        const double k = Wendland(std::sqrt(dx * dx + dy * dy) / a);
        if (k <= 0.0) continue;
        double& zb = z_[static_cast<size_t>(j) * g.nx + i];
        if (o_.taylor_injection) {
          const double zloc =
              in.z + in.zx * dx + in.zy * dy + 0.5 * (in.hxx * dx * dx + 2 * in.hxy * dx * dy + in.hyy * dy * dy);
          zb += o_.gain * k * (zloc - zb);
        } else {
          zb += o_.gain * k * (in.z - zc);
        }
      }
    }
  }
  // (2) propagation with theta-hat (D clamped), stable sub-steps.
  op_.terms = terms;
  op_.theta.assign(theta.data(), theta.data() + theta.size());
  for (size_t i = 0; i < terms.size(); ++i) {
    double& th = op_.theta[i];
    if (!std::isfinite(th)) th = 0.0;  // a faulty estimate must not poison the map
    if (terms[i] == Term::kLap) th = std::min(std::max(th, 0.0), o_.max_diffusivity);
    if (terms[i] == Term::kZx || terms[i] == Term::kZy) th = std::min(std::max(th, -o_.max_speed), o_.max_speed);
    if (terms[i] == Term::kZ) th = std::min(th, 0.0);  // growth would blow the map up; decay only
  }
  // Advection on the grid needs some diffusion (cell Peclet <= 1); an identified D below that
  // (or a clamped negative one) is raised to it, and the lap term added if absent.
  const double dmin = MinStableDiffusivity(g, op_);
  if (dmin > 0) {
    bool has_lap = false;
    for (size_t i = 0; i < terms.size(); ++i)
      if (terms[i] == Term::kLap) {
        op_.theta[i] = std::max(op_.theta[i], dmin);
        has_lap = true;
      }
    if (!has_lap) {
      op_.terms.push_back(Term::kLap);
      op_.theta.push_back(dmin);
    }
  }
  int n = o_.substeps;
  if (n == 0) {
    double zmax = 0.0;
    for (double v : z_) zmax = std::max(zmax, std::abs(v));
    const double dt = StableExplicitStep(g, op_, zmax, 0.0, o_.safety);
    // In double until clamped: a tiny safety or dt asks for more sub-steps than an int holds.
    const double want = std::ceil(o_.ts_s / dt - 1e-12);
    n = want >= o_.max_substeps ? o_.max_substeps : std::max(1, static_cast<int>(want));
  }
  last_substeps_ = n;
  ExplicitSteps(g, op_, o_.ts_s / n, n, nullptr, &z_, &scratch_);
}

}  // namespace coplan
