// Parameters on the wire and back: theta, its covariance and the robust covariance survive; a
// sample without a robust covariance (an older publisher, or a hand-written one from coplan-topic)
// falls back to the plain one; malformed samples are refused.
#include <gtest/gtest.h>

#include <cmath>

#include "coplan/node.hpp"
#include "coplan/sensor.hpp"

namespace coplan {
namespace {

Rls Identified() {
  RlsOptions o;
  o.bias_compensation = false;
  Rls rls({Term::kLap, Term::kZx}, o);
  GaussianStream g(3);
  for (int k = 0; k < 50; ++k) {
    RlsRow r;
    r.phi.resize(2);
    r.phi << 400 * g.Next(), 100 * g.Next();
    r.y = 0.004 * r.phi(0) - 0.003 * r.phi(1) + 2.0 * g.Next();
    r.cov_phi = ThetaMat::Zero(2, 2);
    r.cov_phi_y = ThetaVec::Zero(2);
    r.var_y = 4.0;
    rls.Update(r);
  }
  return rls;
}

TEST(ParametersWire, RoundTripKeepsThetaAndBothCovariances) {
  const Rls rls = Identified();
  const wire::Parameters w = ToWire(rls, {"lap", "z_x"}, 1, 7, 123);
  EXPECT_EQ(w.formation_id, 1);
  EXPECT_EQ(w.step, 7);
  EXPECT_EQ(w.terms, "lap,z_x");
  ThetaVec th;
  ThetaMat cov, robust;
  ASSERT_TRUE(FromWire(w, &th, &cov, &robust));
  EXPECT_EQ(th, rls.theta());  // doubles copied, not recomputed: exact
  EXPECT_EQ(cov, rls.covariance());
  EXPECT_EQ(robust, rls.robust_covariance());
  EXPECT_NE(robust, cov);  // the rows' residuals made the robust one differ
}

TEST(ParametersWire, MissingRobustCovarianceFallsBackToThePlainOne) {
  wire::Parameters w = ToWire(Identified(), {"lap", "z_x"}, 0, 1, 0);
  w.cov_robust.clear();
  ThetaVec th;
  ThetaMat cov, robust;
  ASSERT_TRUE(FromWire(w, &th, &cov, &robust));
  EXPECT_EQ(robust, cov);
}

TEST(ParametersWire, MalformedSamplesAreRefused) {
  const wire::Parameters good = ToWire(Identified(), {"lap", "z_x"}, 0, 1, 0);
  ThetaVec th;
  ThetaMat cov, robust;
  wire::Parameters w = good;
  w.cov_robust.pop_back();  // 3 values for a 2x2 matrix
  EXPECT_FALSE(FromWire(w, &th, &cov, &robust));
  w = good;
  w.cov_robust[0] = NAN;
  EXPECT_FALSE(FromWire(w, &th, &cov, &robust));
  EXPECT_TRUE(FromWire(w, &th, &cov));  // the caller that ignores the robust one is unaffected
  w = good;
  w.cov.resize(3);
  EXPECT_FALSE(FromWire(w, &th, &cov, &robust));
}

}  // namespace
}  // namespace coplan
