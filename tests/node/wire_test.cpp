// Parameters and CenterEstimate on the wire and back. Parameters: theta, its covariance and the robust covariance
// survive; a sample without a robust covariance (an older publisher, or a hand-written one from coplan-topic) falls
// back to the plain one; malformed samples are refused.
#include <cmath>

#include <gtest/gtest.h>

#include "coplan/fusion_wire.hpp"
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

// A CenterEstimate on the wire and back: every field the consumers use survives (the shift
// too, which the wire dropped before); an invalid or non-finite sample is refused and leaves
// the consumer's estimate as it was.
CenterEstimate SomeEstimate() {
  CenterEstimate e;
  e.center = Eigen::Vector2d(1.25, 2.5);
  for (int i = 0; i < 6; ++i) {
    e.q_now(i) = 100.0 + i;
    e.q_prev(i) = 90.0 - i;
  }
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < 12; ++c) e.cov(r, c) = r == c ? 4.0 + r : 0.1 * std::min(r, c) / (1 + std::max(r, c));
  e.z_t = -0.75;
  e.z_t_std = 0.5;
  e.step = 41;
  e.shift_m = 0.0375;
  e.has_prev = true;
  return e;
}

TEST(CenterEstimateWire, RoundTripKeepsEveryField) {
  const CenterEstimate e = SomeEstimate();
  const wire::CenterEstimate w = ToWire(e, 1, 41, 123, 2, {3});
  EXPECT_TRUE(w.valid);
  CenterEstimate back;
  ASSERT_TRUE(FromWire(w, &back));
  EXPECT_EQ(back.center, e.center);
  EXPECT_EQ(back.q_now, e.q_now);
  EXPECT_EQ(back.q_prev, e.q_prev);
  EXPECT_EQ(back.cov, e.cov);  // symmetric: the upper triangle carries it all
  EXPECT_EQ(back.z_t, e.z_t);
  EXPECT_EQ(back.z_t_std, e.z_t_std);
  EXPECT_EQ(back.step, e.step);
  EXPECT_EQ(back.shift_m, e.shift_m);
  EXPECT_EQ(back.has_prev, e.has_prev);
  EXPECT_EQ(w.rejected_readings, 2u);
  EXPECT_EQ(w.lost_agents, std::vector<int32_t>{3});
}

TEST(CenterEstimateWire, InvalidSamplesAreRefusedAndLeaveTheEstimate) {
  const CenterEstimate kept = SomeEstimate();
  CenterEstimate e = SomeEstimate();
  e.q_now(3) = NAN;
  const wire::CenterEstimate nan_now = ToWire(e, 0, 1, 0, 0, {});
  EXPECT_FALSE(nan_now.valid);  // the publisher says so
  CenterEstimate out = kept;
  EXPECT_FALSE(FromWire(nan_now, &out));
  EXPECT_EQ(out.q_now, kept.q_now);
  wire::CenterEstimate lying = ToWire(SomeEstimate(), 0, 1, 0, 0, {});
  lying.cov_upper[5] = INFINITY;  // says valid, is not: refused all the same
  EXPECT_FALSE(FromWire(lying, &out));
  wire::CenterEstimate said_invalid = ToWire(SomeEstimate(), 0, 1, 0, 0, {});
  said_invalid.valid = false;
  EXPECT_FALSE(FromWire(said_invalid, &out));
  EXPECT_EQ(out.cov, kept.cov);
}

}  // namespace
}  // namespace coplan
