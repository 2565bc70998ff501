// One formation's fusion stage (what coplan-fusion runs and coplan-sim runs in-process):
// cooperative KF step on the readings of step k, then the RLS update from the smoothed pair.
#pragma once
#include <vector>

#include "coplan/cooperative_kf.hpp"
#include "coplan/rls.hpp"

namespace coplan {

class FormationFusion {
 public:
  FormationFusion(const CooperativeKfOptions& kf, const std::vector<Term>& terms, const RlsOptions& rls)
      : kf_(kf), rls_(terms, rls), ts_s_(kf.ts_s) {}
  // Readings in slot order (agent i of the formation at index i); NaN = missing.
  void Step(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& readings) {
    kf_.Step(positions, readings);
    if (kf_.smoothed_valid()) rls_.Update(kf_.smoothed(), ts_s_);
  }
  const CenterEstimate& estimate() const { return kf_.estimate(); }
  const CooperativeKf& kf() const { return kf_; }
  const Rls& rls() const { return rls_; }

 private:
  CooperativeKf kf_;
  Rls rls_;
  double ts_s_;
};

}  // namespace coplan
