// Global Luenberger-type observer over a grid (You & Wu, eq. 10):
//   z-bar(r,k+1) = Phi-bar(r,k) Theta-hat(k)
//                 + sigma(r - r_c^k) (z-hat - z-bar)(r_c^k, k)
//                 + sigma(r - r_c^k) sum_i theta_i ts (phi_i(z-hat...) - phi_i(z-bar...)).
// The Dirac sigma is realised as a compact Wendland C2 kernel K(|r - r_c|/a) with gain g:
//   (1) injection: z-bar(r) += g K(r) (z-loc(r) - z-bar(r)), where z-loc is the filter's local
//       quadratic about r_c (value, gradient and Hessian: the paper's three Dirac "measurements");
//       with injection = "value" only z-hat - z-bar(r_c) is injected;
//   (2) propagation: z-bar += dt sum_i theta_i phi_i(z-bar) over n sub-steps of ts (the model
//       term of the injected field reproduces the paper's phi(z-hat) - phi(z-bar) correction).
// The diffusion coefficient used is clamped to [0, max_diffusivity] (a negative estimate
// would run the heat equation backward), advection to [-max_speed, max_speed], decay to <= 0,
// and sub-steps keep the explicit scheme stable.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coplan/grid.hpp"
#include "coplan/spline.hpp"
#include "coplan/terms.hpp"

namespace coplan {

struct ObserverOptions {
  GridGeometry grid = GridGeometry::Spanning(3.5, 3.5, 71, 71);  // the scenario's default map grid
  double ts_s = 1.0;
  double ambient = 0.0;           // initial map and Dirichlet boundary value, units
  int substeps = 0;               // 0 = automatic (stability limit), else fixed
  int max_substeps = 2000;        // cap for automatic sub-stepping
  double safety = 0.9;            // fraction of the explicit stability limit
  double max_diffusivity = 0.05;  // m^2/s, clamp on the identified D used by the map
  double max_speed = 0.05;        // m/s, clamp on each identified advection component
  double kernel_radius_m = 0.35;  // support radius a of the injection kernel
  double gain = 0.8;              // injection gain g in (0, 1]
  bool taylor_injection = true;   // false = inject the centre value only
  bool IsValid(std::string* error) const;
  // Whether substeps (when set, > 0) keep the explicit scheme stable for D up to
  // max_diffusivity (one of IsValid's rules, on its own so a caller can name the key).
  bool SubstepsStable() const;
};

// Filter output at one formation centre, as the observer consumes it.
struct Injection {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // m
  double z = 0, zx = 0, zy = 0;                      // z-hat, grad z-hat
  double hxx = 0, hxy = 0, hyy = 0;                  // Hessian estimate
};

class GlobalObserver {
 public:
  explicit GlobalObserver(const ObserverOptions& o);
  // z-bar and grad z-bar at a point (bicubic, C1), before this step's injection.
  FieldSample Probe(double x, double y) const;
  // One step k -> k+1: inject at every centre, then propagate with theta-hat.
  void Step(const std::vector<Term>& terms, const ThetaVec& theta, const std::vector<Injection>& injections);
  const std::vector<double>& values() const { return z_; }
  // Replaces the map (warm start from a prior map); size must match the grid.
  bool SetValues(const std::vector<double>& z);
  const GridGeometry& geometry() const { return o_.grid; }
  int last_substeps() const { return last_substeps_; }
  // Number of sub-steps a fixed configuration needs for diffusivity d (for validation).
  static int RequiredSubsteps(const ObserverOptions& o, double d);

 private:
  ObserverOptions o_;
  std::vector<double> z_, scratch_;
  int last_substeps_ = 0;
  ModelOperator op_;
};

}  // namespace coplan
