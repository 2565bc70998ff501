#include <cmath>

#include <gtest/gtest.h>

#include "coplan/formation_fusion.hpp"
#include "coplan/formation_shape.hpp"
#include "coplan/random.hpp"

namespace coplan {
namespace {

constexpr double kPoseStdM = 0.01;  // robot.pose_noise_m: the robot simulator's pose noise per axis
constexpr double kShapeQM = 0.001;  // fusion.shape_q_m's default

// Centre + triangle of 0.3 m (the default formation), turned by angle.
std::vector<Eigen::Vector2d> Pattern(const Eigen::Vector2d& c, double angle) {
  std::vector<Eigen::Vector2d> p = {c};
  for (int i = 0; i < 3; ++i) {
    const double a = angle + 2.0 * M_PI * i / 3.0;
    p.push_back(c + 0.3 * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return p;
}

Eigen::Vector2d Mean(const std::vector<Eigen::Vector2d>& p) {
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const auto& x : p) m += x;
  return m / static_cast<double>(p.size());
}

struct ShapeRun {
  double offset_rms_m = 0;  // the filtered offsets' error against the true ones, RMS per axis
  double std_ratio = 0;     // RMS of (position error / its reported std), per axis
  double centre_moved_m = 0;
};

// kSteps steps of a formation moving 1 cm every other step and turning by spin, its positions
// reported with kPoseStdM of noise; the filter told told_spin. Figures over the last half.
ShapeRun RunShape(double spin, double told_spin) {
  constexpr int kSteps = 400;
  ShapeFilter shape(kShapeQM, told_spin);
  GaussianStream noise(3);
  ShapeRun r;
  double e2 = 0, z2 = 0;
  int n = 0;
  std::vector<Eigen::Vector2d> out;
  std::vector<double> out_std;
  for (int k = 0; k < kSteps; ++k) {
    const std::vector<Eigen::Vector2d> truth = Pattern(Eigen::Vector2d(0.5 + 0.01 * (k / 2), 1.0), spin * k);
    std::vector<Eigen::Vector2d> reported = truth;
    for (auto& p : reported) p += kPoseStdM * Eigen::Vector2d(noise.Next(), noise.Next());
    shape.Apply(reported, std::vector<double>(reported.size(), kPoseStdM), &out, &out_std);
    r.centre_moved_m = std::max(r.centre_moved_m, (Mean(out) - Mean(reported)).norm());
    if (k < kSteps / 2) continue;
    for (size_t i = 0; i < truth.size(); ++i) {
      const Eigen::Vector2d offset_err = (out[i] - Mean(out)) - (truth[i] - Mean(truth));
      e2 += offset_err.squaredNorm() / 2;
      z2 += (out[i] - truth[i]).squaredNorm() / 2 / (out_std[i] * out_std[i]);
      ++n;
    }
  }
  r.offset_rms_m = std::sqrt(e2 / n);
  r.std_ratio = std::sqrt(z2 / n);
  return r;
}

TEST(ShapeFilter, ExactPositionsPassThroughBitForBit) {
  ShapeFilter shape(kShapeQM, 0.1);
  const std::vector<Eigen::Vector2d> p = Pattern(Eigen::Vector2d(1.0, 2.0), 0.3);
  std::vector<Eigen::Vector2d> out;
  std::vector<double> out_std;
  for (int k = 0; k < 3; ++k) {
    shape.Apply(p, {}, &out, &out_std);
    ASSERT_EQ(out.size(), p.size());
    for (size_t i = 0; i < p.size(); ++i) {
      EXPECT_EQ(out[i], p[i]);
      EXPECT_EQ(out_std[i], 0.0);
    }
    shape.Apply(p, std::vector<double>(p.size(), 0.0), &out, &out_std);
    for (size_t i = 0; i < p.size(); ++i) EXPECT_EQ(out[i], p[i]);
  }
}

TEST(ShapeFilter, AMovingFormationsOffsetsAverageThePoseNoiseAndKeepTheCentre) {
  const ShapeRun r = RunShape(0.0, 0.0);
  // A random walk of q under noise s settles at a std of about sqrt(q s) = 3.2 mm (0.32 s);
  // 0.45 s allows the offsets' share of the centre's noise.
  EXPECT_LT(r.offset_rms_m, 0.45 * kPoseStdM);
  // The stds it reports (offset and centre) are those of the errors: 0.7-1.3 for 800 samples.
  EXPECT_GT(r.std_ratio, 0.7);
  EXPECT_LT(r.std_ratio, 1.3);
  EXPECT_LT(r.centre_moved_m, 1e-12);  // the filter's centre is the reported one
}

TEST(ShapeFilter, ASpinningPatternIsFollowedWhenTheSpinIsKnown) {
  constexpr double kSpin = 0.05;  // rad a step: 15 mm a step at 0.3 m
  const ShapeRun told = RunShape(kSpin, kSpin), untold = RunShape(kSpin, 0.0);
  EXPECT_LT(told.offset_rms_m, 0.45 * kPoseStdM);
  EXPECT_GT(untold.offset_rms_m, kPoseStdM);  // a random walk alone lags the turn
}

TEST(ShapeFilter, AMissingPositionStaysMissingAndTheOthersKeepTheCentre) {
  ShapeFilter shape(kShapeQM, 0.0);
  GaussianStream noise(5);
  std::vector<Eigen::Vector2d> out;
  std::vector<double> out_std;
  for (int k = 0; k < 50; ++k) {
    std::vector<Eigen::Vector2d> p = Pattern(Eigen::Vector2d(1.0, 1.0), 0.0);
    for (auto& x : p) x += kPoseStdM * Eigen::Vector2d(noise.Next(), noise.Next());
    if (k >= 20 && k < 30) p[2] = Eigen::Vector2d(NAN, NAN);
    shape.Apply(p, std::vector<double>(p.size(), kPoseStdM), &out, &out_std);
    Eigen::Vector2d in = Eigen::Vector2d::Zero(), got = Eigen::Vector2d::Zero();
    int n = 0;
    for (size_t i = 0; i < p.size(); ++i) {
      EXPECT_EQ(out[i].allFinite(), p[i].allFinite()) << "step " << k;
      if (!p[i].allFinite()) continue;
      in += p[i];
      got += out[i];
      ++n;
    }
    EXPECT_LT((got - in).norm() / n, 1e-12) << "step " << k;
  }
}

}  // namespace
}  // namespace coplan

namespace coplan {
namespace {

// A quadratic field in space, linear in time (as kf_test.cpp's): the filter's model is exact.
double Field(const Eigen::Vector2d& r, double t) {
  return 500 + 120 * r.x() - 80 * r.y() + 0.5 * (-900 * r.x() * r.x() + 300 * r.x() * r.y() - 600 * r.y() * r.y()) -
         2.0 * t;
}
constexpr double kLap = -1500;

struct LapError {
  double mean = 0, rms = 0;
};

// The filter's lap z-hat over the last half of 600 steps of a formation moving 1 cm every other
// step, readings (noise 1) at the true places, positions reported with kPoseStdM of noise.
LapError LapHatError(double shape_q_m, double pose_std_m = kPoseStdM) {
  constexpr int kSteps = 600;
  CooperativeKfOptions ko;
  ko.sensor_noise_std = 1.0;
  ko.shape_q_m = shape_q_m;
  FormationFusion fusion(ko, {Term::kLap}, RlsOptions{});
  GaussianStream noise(9);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int k = 0; k < kSteps; ++k) {
    const std::vector<Eigen::Vector2d> truth = Pattern(Eigen::Vector2d(0.2 + 0.01 * (k / 2), 0.4), 0.0);
    std::vector<Eigen::Vector2d> reported = truth;
    std::vector<double> rd;
    for (size_t i = 0; i < truth.size(); ++i) {
      rd.push_back(Field(truth[i], k) + noise.Next());
      reported[i] += pose_std_m * Eigen::Vector2d(noise.Next(), noise.Next());
    }
    fusion.Step(reported, rd, std::vector<double>(reported.size(), pose_std_m));
    if (k < kSteps / 2) continue;
    const double e = fusion.estimate().Now().lap - kLap;
    sum += e;
    sum2 += e * e;
    ++n;
  }
  return {sum / n, std::sqrt(sum2 / n)};
}

TEST(ShapeFilter, KeepsPoseNoiseOutOfTheFiltersLaplacian) {
  const LapError exact = LapHatError(kShapeQM, 0.0), off = LapHatError(0.0), on = LapHatError(kShapeQM);
  std::printf(
      "lap-hat error (truth %.0f): exact positions mean %.1f rms %.1f; 1 cm pose noise as reported mean %.1f rms "
      "%.1f, shape filtered mean %.1f rms %.1f\n",
      kLap, exact.mean, exact.rms, off.mean, off.rms, on.mean, on.rms);
  // Measured: as reported -109 / 346, filtered -66 / 252, exact positions -1 / 37 (seed 9). The
  // filter must take at least a fifth off the error and the bias.
  constexpr double kAtMost = 0.8;
  EXPECT_LT(on.rms, kAtMost * off.rms);
  EXPECT_LT(std::abs(on.mean), kAtMost * std::abs(off.mean));
}

}  // namespace
}  // namespace coplan
