#include <cmath>

#include <gtest/gtest.h>

#include "coplan/cooperative_kf.hpp"
#include "coplan/formation_fusion.hpp"
#include "coplan/local_quadratic.hpp"
#include "coplan/random.hpp"
#include "coplan/sensor.hpp"

namespace coplan {
namespace {

// A quadratic field in space, linear in time: the filter's model is exact for it.
struct Quadratic {
  double z0 = 500, gx = 120, gy = -80, hxx = -900, hxy = 150, hyy = -600, zt = -2.0;
  double operator()(const Eigen::Vector2d& r, double t) const {
    return z0 + gx * r.x() + gy * r.y() + 0.5 * (hxx * r.x() * r.x() + 2 * hxy * r.x() * r.y() + hyy * r.y() * r.y()) +
           zt * t;
  }
};

std::vector<Eigen::Vector2d> Triangle(double a) {
  return {{0, 0}, {a, 0}, {-0.5 * a, 0.5 * std::sqrt(3.0) * a}, {-0.5 * a, -0.5 * std::sqrt(3.0) * a}};
}

// Positions and readings of centre + triangle (0.3 m) about c at step k, slot `lost` silent (-1: none).
void TriangleSnapshot(const Quadratic& f, const Eigen::Vector2d& c, int k, int lost, std::vector<Eigen::Vector2d>* pos,
                      std::vector<double>* rd) {
  pos->clear();
  rd->clear();
  const auto t = Triangle(0.3);
  for (int i = 0; i < 4; ++i) {
    pos->push_back(c + t[static_cast<size_t>(i)]);
    rd->push_back(i == lost ? NAN : f(c + t[static_cast<size_t>(i)], k));
  }
}

// The filter covariance is symmetric positive definite; the published 12x12 covariance of the
// (k, k-1) pair is a linear image of it, positive semi-definite (rank 9).
void ExpectSpd(const CooperativeKf& kf) {
  const Eigen::MatrixXd P = kf.covariance();
  EXPECT_LT((P - P.transpose()).norm(), 1e-12 * P.norm());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(P);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  const Eigen::MatrixXd C = kf.estimate().cov;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ec(C);
  EXPECT_GT(ec.eigenvalues().minCoeff(), -1e-9 * C.norm());
}

TEST(FormationValidation, RefusesConcyclicCollinearAndTooSmall) {
  std::string why;
  EXPECT_TRUE(ValidateFormation(Triangle(0.3), &why)) << why;
  const std::vector<Eigen::Vector2d> square = {{0.3, 0}, {-0.3, 0}, {0, 0.3}, {0, -0.3}};
  EXPECT_FALSE(ValidateFormation(square, &why));
  EXPECT_NE(why.find("one circle"), std::string::npos) << why;
  const std::vector<Eigen::Vector2d> line = {{0, 0}, {0.1, 0}, {0.2, 0}, {-0.3, 0}};
  EXPECT_FALSE(ValidateFormation(line, &why));
  EXPECT_FALSE(ValidateFormation({{0, 0}, {0.1, 0}}, &why));
  EXPECT_NE(why.find("at least 3"), std::string::npos);
}

TEST(CooperativeKf, StaticFormationRecoversValueLaplacianAndTimeDerivative) {
  // Readings carry 1 unit of noise; after 200 steps the estimates average it down.
  CooperativeKfOptions o;
  o.sensor_noise_std = 1.0;
  o.q_hess_rel = o.q_grad_rel = o.q_zt_rel = 0.0;
  CooperativeKf kf(o);
  Quadratic f;
  GaussianStream noise(7);
  const Eigen::Vector2d c(0.2, -0.1);
  for (int k = 0; k < 200; ++k) {
    std::vector<Eigen::Vector2d> pos;
    std::vector<double> rd;
    for (const auto& d : Triangle(0.3)) {
      pos.push_back(c + d);
      rd.push_back(f(c + d, k) + noise.Next());
    }
    kf.Step(pos, rd);
  }
  const CenterEstimate& e = kf.estimate();
  const double lap = f.hxx + f.hyy;
  // Tolerances: 5 sigma of the reported posterior, which the test also checks is small.
  const double sz = std::sqrt(e.cov(0, 0)), sl = std::sqrt(e.cov(3, 3) + e.cov(5, 5) + 2 * e.cov(3, 5));
  EXPECT_LT(sz, 1.0);
  EXPECT_LT(sl, 50.0);
  EXPECT_NEAR(e.q_now(0), f(c, 199), 5 * sz);
  EXPECT_NEAR(e.Now().lap, lap, 5 * sl);
  EXPECT_NEAR(e.z_t, f.zt, 5 * e.z_t_std + 0.05);
  ExpectSpd(kf);
  EXPECT_EQ(kf.status().rejected_gate, 0);
}

// Robots report their positions with an error (the pose's std): on a steep field a reading's
// error through the gradient, not the sensor's noise, dominates. With the position std given,
// the filter's reported std of z covers its error (normalised RMS near 1) and the gate keeps the
// readings; without it, the filter claims the sensor's precision and is wrong by many sigmas.
TEST(CooperativeKf, APositionStdEntersEachReadingsVarianceThroughTheGradient) {
  constexpr double kPosStdM = 0.01;  // robot.pose_noise_m
  Quadratic f;
  f.gx = 5000;  // a reading 1 cm off: 50 units, against 1 unit of sensor noise
  const Eigen::Vector2d c(0.1, 0.2);
  auto normalised_rms = [&](bool given, long long* gated) {
    double sum = 0;
    int n = 0;
    *gated = 0;
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      CooperativeKfOptions o;
      o.sensor_noise_std = 1.0;
      CooperativeKf kf(o);
      GaussianStream noise(seed), pose(seed + 100);
      for (int k = 0; k < 300; ++k) {
        std::vector<Eigen::Vector2d> pos;
        std::vector<double> rd;
        const double a = 0.1 * k;  // spinning, so that one formation of four separates gradient and Hessian
        for (const auto& d : Triangle(0.3)) {
          const Eigen::Vector2d r =
              c + Eigen::Vector2d(std::cos(a) * d.x() - std::sin(a) * d.y(), std::sin(a) * d.x() + std::cos(a) * d.y());
          rd.push_back(f(r, k) + noise.Next());
          pos.push_back(r + kPosStdM * Eigen::Vector2d(pose.Next(), pose.Next()));
        }
        kf.Step(pos, rd, given ? std::vector<double>(4, kPosStdM) : std::vector<double>{});
        // The estimate's value at its own (reported) centre against the truth there, every 25
        // steps after a warm-up (samples far enough apart to be nearly independent).
        const CenterEstimate& e = kf.estimate();
        if (k >= 50 && k % 25 == 0) {
          const double err = e.q_now(0) - f(e.center, k);
          sum += err * err / e.cov(0, 0);
          ++n;
        }
      }
      *gated += kf.status().rejected_gate;
    }
    return std::sqrt(sum / n);
  };
  long long gated_given = 0, gated_not = 0;
  const double with_std = normalised_rms(true, &gated_given), without = normalised_rms(false, &gated_not);
  // 40 samples give the RMS to about +-11 %; the first-order variance leaves out the curvature
  // term (s^2 |H| / 2, 0.05 units here): consistent within a factor of 1.6.
  RecordProperty("normalised_rms_given", std::to_string(with_std));
  RecordProperty("normalised_rms_not_given", std::to_string(without));
  EXPECT_GT(with_std, 1 / 1.6);
  EXPECT_LT(with_std, 1.6);
  EXPECT_GT(without, 5.0);
  EXPECT_EQ(gated_given, 0);
  EXPECT_GT(gated_not, 100);
}

TEST(CooperativeKf, MovingSpinningFormationAlsoRecoversTheGradient) {
  CooperativeKfOptions o;
  o.sensor_noise_std = 0.5;
  o.q_hess_rel = o.q_grad_rel = o.q_zt_rel = 0.0;
  CooperativeKf kf(o);
  Quadratic f;
  GaussianStream noise(3);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector2d c(0.3 * std::cos(0.02 * k), 0.3 * std::sin(0.02 * k));
    const double a = 0.1 * k;
    std::vector<Eigen::Vector2d> pos;
    std::vector<double> rd;
    for (const auto& d : Triangle(0.3)) {
      const Eigen::Vector2d r =
          c + Eigen::Vector2d(std::cos(a) * d.x() - std::sin(a) * d.y(), std::sin(a) * d.x() + std::cos(a) * d.y());
      pos.push_back(r);
      rd.push_back(f(r, k) + 0.5 * noise.Next());
    }
    kf.Step(pos, rd);
  }
  const CenterEstimate& e = kf.estimate();
  const Eigen::Vector2d c = e.center;
  // Gradient of the quadratic at the centre; 5 reported sigmas.
  const double gx = f.gx + f.hxx * c.x() + f.hxy * c.y(), gy = f.gy + f.hxy * c.x() + f.hyy * c.y();
  EXPECT_NEAR(e.q_now(1), gx, 5 * std::sqrt(e.cov(1, 1)));
  EXPECT_NEAR(e.q_now(2), gy, 5 * std::sqrt(e.cov(2, 2)));
  EXPECT_LT(std::sqrt(e.cov(1, 1)), 15.0);  // converged: 1 % of |grad z|
  ExpectSpd(kf);
}

TEST(CooperativeKf, NonFiniteReadingsAndOutliersAreLeftOutAndCounted) {
  CooperativeKfOptions o;
  o.sensor_noise_std = 1.0;
  CooperativeKf kf(o);
  Quadratic f;
  const Eigen::Vector2d c(0, 0);
  std::vector<Eigen::Vector2d> pos;
  std::vector<double> rd;
  for (int k = 0; k < 50; ++k) {
    TriangleSnapshot(f, c, k, -1, &pos, &rd);
    if (k == 30) rd[1] = std::nan("");
    if (k == 40) rd[2] += 1e4;  // a gross outlier: one reading of four
    if (k == 45) pos[3] = Eigen::Vector2d(INFINITY, 0);
    kf.Step(pos, rd);
  }
  EXPECT_EQ(kf.status().rejected_nonfinite, 2);
  EXPECT_EQ(kf.status().rejected_gate, 1);
  EXPECT_NEAR(kf.estimate().q_now(0), f(c, 49), 1.0);
  ExpectSpd(kf);
}

// A step where nobody reported (every reading late in real time) is still one step of time: the
// filter predicts in place, so its step count and its time derivative stay true.
TEST(CooperativeKf, AStepWithNoReadingStillAdvancesTime) {
  CooperativeKfOptions o;
  o.sensor_noise_std = 1.0;
  CooperativeKf kf(o);
  Quadratic f;
  const Eigen::Vector2d c(0.1, -0.2);
  const std::vector<Eigen::Vector2d> none(4, Eigen::Vector2d(NAN, NAN));
  const std::vector<double> no_reading(4, NAN);
  kf.Step(none, no_reading);  // before the first reading: nothing to estimate yet
  EXPECT_FALSE(kf.initialized());
  std::vector<Eigen::Vector2d> pos;
  std::vector<double> rd;
  for (int k = 0; k < 40; ++k) {
    if (k == 20 || k == 21) {
      kf.Step(none, no_reading);
      continue;
    }
    TriangleSnapshot(f, c, k, -1, &pos, &rd);
    kf.Step(pos, rd);
  }
  EXPECT_EQ(kf.estimate().step, 39);
  EXPECT_EQ(kf.status().rejected_nonfinite, 12);  // 3 silent steps x 4 agents
  // Value and time derivative as if no step had been skipped (the readings are noise-free; the
  // bound is the process-noise-limited tracking error measured on the uninterrupted run, x2).
  EXPECT_NEAR(kf.estimate().q_now(0), f(c, 39), 0.5);
  EXPECT_NEAR(kf.estimate().z_t, f.zt, 0.1);
  ExpectSpd(kf);
}

// Information sum h h' of a snapshot of readings at the given offsets.
Eigen::Matrix<double, 6, 6> SnapshotInfo(const std::vector<Eigen::Vector2d>& offsets) {
  Eigen::Matrix<double, 6, 6> omega = Eigen::Matrix<double, 6, 6>::Zero();
  for (const auto& d : offsets) {
    const Eigen::Matrix<double, 1, 6> h = TaylorRow(d);
    omega += h.transpose() * h;
  }
  return omega;
}

TEST(SnapshotEstimable, ZAndLapFromTheReadingsGeometry) {
  const auto t = Triangle(0.3);  // centre + triangle
  EXPECT_TRUE(SnapshotEstimable(SnapshotInfo(t), true));
  // The centre lost: three agents on one circle about the centre, z only together with lap z.
  EXPECT_FALSE(SnapshotEstimable(SnapshotInfo({t[1], t[2], t[3]}), false));
  // A ring agent lost: z from the centre agent, lap z not from one snapshot.
  EXPECT_TRUE(SnapshotEstimable(SnapshotInfo({t[0], t[1], t[2]}), false));
  EXPECT_FALSE(SnapshotEstimable(SnapshotInfo({t[0], t[1], t[2]}), true));
  // Without a centre agent, z is one of six unknowns: three agents at different radii do not
  // give it, six not on one conic (two triangles at two radii) do.
  EXPECT_FALSE(SnapshotEstimable(SnapshotInfo({{0.3, 0}, {-0.1, 0.2}, {-0.05, -0.25}}), false));
  std::vector<Eigen::Vector2d> two_radii;
  for (int i = 0; i < 6; ++i) {
    const double a = i * M_PI / 3, r = i % 2 ? 0.15 : 0.3;
    two_radii.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  EXPECT_TRUE(SnapshotEstimable(SnapshotInfo(two_radii), true));
  EXPECT_FALSE(SnapshotEstimable(Eigen::Matrix<double, 6, 6>::Zero(), false));  // no reading
  // Scale-free: the same pattern 100 times smaller.
  EXPECT_TRUE(SnapshotEstimable(SnapshotInfo(Triangle(0.003)), true));
  EXPECT_FALSE(SnapshotEstimable(SnapshotInfo({{0.003, 0}, {-0.003, 0}, {0, 0.003}}), false));
}

// Robots hold a formation to centimetres, not exactly: the exact test finds z inestimable from
// one snapshot of centre + triangle then, SnapshotSeparatesZ does not; the ring alone (the centre
// lost) stays confounded under the same errors. Offsets relative to the readings' mean, as the
// filter takes them.
TEST(CooperativeKf, AHeldFormationSeparatesZOnlyOffOneCircle) {
  constexpr double kHeldToM = 0.02;  // per axis, the robots' formation error (robot.pose_noise_m is 1 cm)
  const double err[4][2] = {{0.7, -0.4}, {-1.0, 0.3}, {0.2, 1.0}, {0.9, -0.8}};  // in units of kHeldToM
  auto held = [&](std::vector<Eigen::Vector2d> p) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (size_t i = 0; i < p.size(); ++i) p[i] += kHeldToM * Eigen::Vector2d(err[i][0], err[i][1]);
    for (const auto& x : p) mean += x / static_cast<double>(p.size());
    for (auto& x : p) x -= mean;
    return p;
  };
  const auto team = held(Triangle(0.3));
  EXPECT_FALSE(SnapshotEstimable(SnapshotInfo(team), false));  // what withheld identification for robots
  EXPECT_TRUE(SnapshotSeparatesZ(SnapshotInfo(team)));
  EXPECT_TRUE(SnapshotSeparatesZ(SnapshotInfo(Triangle(0.3))));  // the exact formation: unchanged
  const std::vector<Eigen::Vector2d> t = Triangle(0.3);
  EXPECT_FALSE(SnapshotSeparatesZ(SnapshotInfo(held({t[1], t[2], t[3]}))));  // the centre lost
  EXPECT_FALSE(SnapshotSeparatesZ(SnapshotInfo({t[1], t[2], t[3]})));
  EXPECT_FALSE(SnapshotSeparatesZ(Eigen::Matrix<double, 6, 6>::Zero()));  // no reading
}

TEST(CooperativeKf, IdentificationIsWithheldOnlyWhileTheAgentsLeftStayConcyclic) {
  CooperativeKfOptions o;
  o.sensor_noise_std = 1.0;
  CooperativeKf kf(o);
  Quadratic f;
  const Eigen::Vector2d c(0.1, -0.2);
  const int window = o.smoother_lag + 2;
  int k = 0;
  std::vector<Eigen::Vector2d> pos;
  std::vector<double> rd;
  auto step = [&](int lost) {
    TriangleSnapshot(f, c, k++, lost, &pos, &rd);
    kf.Step(pos, rd);
  };
  for (int i = 0; i < 30; ++i) step(-1);
  EXPECT_TRUE(kf.identifiable());
  for (int i = 0; i < window - 1; ++i) step(0);  // the centre reading missing: not yet persistent
  EXPECT_TRUE(kf.identifiable());
  step(0);
  EXPECT_FALSE(kf.identifiable());
  for (int i = 0; i < 5; ++i) step(0);
  EXPECT_FALSE(kf.identifiable());
  EXPECT_EQ(kf.status().unidentifiable_steps, 6);
  step(-1);  // the centre back
  EXPECT_TRUE(kf.identifiable());
  for (int i = 0; i < 3 * window; ++i) step(2);  // a ring agent lost for good: z still estimable
  EXPECT_TRUE(kf.identifiable());
  EXPECT_EQ(kf.status().unidentifiable_steps, 6);
  // The centre agent reporting outliers (gated out) is still there: not a lost centre.
  const long long gated_before = kf.status().rejected_gate;
  for (int i = 0; i < 2 * window; ++i) {
    TriangleSnapshot(f, c, k++, -1, &pos, &rd);
    rd[0] += 1000;  // 1000 sigma
    kf.Step(pos, rd);
  }
  EXPECT_EQ(kf.status().rejected_gate - gated_before, 2 * window);
  EXPECT_TRUE(kf.identifiable());
  EXPECT_EQ(kf.status().unidentifiable_steps, 6);
}

TEST(FormationFusion, TakesNoIdentificationRowWhileUnidentifiable) {
  CooperativeKfOptions ko;
  ko.sensor_noise_std = 1.0;
  FormationFusion fusion(ko, {Term::kLap}, RlsOptions{});
  Quadratic f;
  const Eigen::Vector2d c(0.1, -0.2);
  std::vector<Eigen::Vector2d> pos;
  std::vector<double> rd;
  auto step = [&](int k, bool centre) {
    TriangleSnapshot(f, c, k, centre ? -1 : 0, &pos, &rd);
    fusion.Step(pos, rd);
  };
  int k = 0;
  for (; k < 40; ++k) step(k, true);
  const RlsStatus before = fusion.rls().status();
  const long long rows_before = before.updates + before.skipped + before.skipped_moving;
  EXPECT_GT(rows_before, 0);
  for (; k < 100; ++k) step(k, false);
  const RlsStatus after = fusion.rls().status();
  const long long withheld = fusion.kf().status().unidentifiable_steps;
  EXPECT_EQ(withheld, 60 - (ko.smoother_lag + 2) + 1);
  // Every step offers the identifier a row except the withheld ones.
  EXPECT_EQ(after.updates + after.skipped + after.skipped_moving - rows_before, 60 - withheld);
}

// A robot formation never holds still to 1e-9 m: its reported poses carry noise. With the poses'
// std given, the paper's identifier takes the rows of a formation that holds still (the noisy
// centre's shifts within kHeldStillSigmas of their std) and still refuses one that moves.
TEST(FormationFusion, HeldStillIsJudgedAgainstThePosesReportedStd) {
  constexpr double kPoseStdM = 0.01;  // the robot simulator's pose noise
  constexpr int kSteps = 400;
  CooperativeKfOptions ko;
  ko.sensor_noise_std = 1.0;
  Quadratic f;
  auto run = [&](double step_m, bool give_std) {
    FormationFusion fusion(ko, {Term::kLap}, RlsOptions{});
    GaussianStream noise(7);
    std::vector<Eigen::Vector2d> pos, noisy;
    std::vector<double> rd;
    for (int k = 0; k < kSteps; ++k) {
      TriangleSnapshot(f, Eigen::Vector2d(0.1 + step_m * k, -0.2), k, -1, &pos, &rd);  // readings at the true places
      noisy = pos;
      for (auto& p : noisy) p += kPoseStdM * Eigen::Vector2d(noise.Next(), noise.Next());
      if (give_std) fusion.Step(noisy, rd, std::vector<double>(noisy.size(), kPoseStdM));
      else fusion.Step(noisy, rd);
    }
    return fusion.rls().status();
  };
  const RlsStatus exact_rule = run(0, false), held = run(0, true), moving = run(0.05, true);
  const long long rows = held.updates + held.skipped_moving;
  EXPECT_GT(rows, kSteps - 30);      // all but the warm-up and the smoother's lag
  EXPECT_EQ(exact_rule.updates, 0);  // 1e-9 m: every noisy step looks moving
  // Within 3.5 sigmas of the shift's std: about 0.2 % of held steps are dropped (1 % allowed).
  EXPECT_LE(held.skipped_moving, rows / 100);
  EXPECT_EQ(moving.updates, 0);  // 5 cm a step is 14 shift sigmas (0.01 / 2 * sqrt(2) m)
}

TEST(CooperativeKf, SmoothedPairDifferenceIsTheFieldChange) {
  CooperativeKfOptions o;
  o.sensor_noise_std = 1.0;
  o.smoother_lag = 5;
  CooperativeKf kf(o);
  Quadratic f;
  GaussianStream noise(11);
  int valid = 0;
  for (int k = 0; k < 120; ++k) {
    const Eigen::Vector2d c(0.01 * (k / 2), 0.0);  // moves every other step
    std::vector<Eigen::Vector2d> pos;
    std::vector<double> rd;
    for (const auto& d : Triangle(0.3)) {
      pos.push_back(c + d);
      rd.push_back(f(c + d, k) + noise.Next());
    }
    kf.Step(pos, rd);
    if (!kf.smoothed_valid()) continue;
    ++valid;
    const CenterEstimate& s = kf.smoothed();
    EXPECT_EQ(s.step, k - 5);
    if (k > 60) {
      // y = z(r_c^j, j) - z(r_c^j, j-1) = zt * ts for this field; 5 sigma of its reported variance.
      const double var_y = s.cov(0, 0) + s.cov(6, 6) - 2 * s.cov(0, 6);
      EXPECT_NEAR(s.q_now(0) - s.q_prev(0), f.zt, 5 * std::sqrt(var_y) + 1e-6);
    }
  }
  EXPECT_EQ(valid, 120 - 6);
}

}  // namespace
}  // namespace coplan
