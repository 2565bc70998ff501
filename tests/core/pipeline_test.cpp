// The mission pipeline as a replica uses it: a copy (a checkpoint) stepped on the same readings
// stays equal to the original to the bit, and its digest says so; a replica that missed one
// reading has another digest; restoring a checkpoint and replaying gives the original back.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "coplan/mission_pipeline.hpp"

namespace coplan {
namespace {

LoopOptions EnsembleMission() {
  LoopOptions o;
  o.formations.push_back({});
  o.formations.back().start_center = Eigen::Vector2d(1.2, 1.5);
  o.formations.back().offsets = {{0.3, 0}, {-0.3, 0}, {0, 0.3}, {0, -0.3}};
  o.steps = 60;
  o.estimator = EstimatorKind::kEnsemble;
  o.ensemble.members = 20;
  o.planner.law = MotionLaw::kInfo;
  return o;
}

// Readings of a fixed Gaussian plume with seeded noise, at the agents' positions; the agents
// move toward the pipeline's waypoints (single integrator), as coplan-sim's do.
class Mission {
 public:
  explicit Mission(const LoopOptions& o) : o_(o), pos_(1), val_(1), rng_(7) {
    for (const auto& d : o.formations[0].offsets) pos_[0].push_back(o.formations[0].start_center + d);
    val_[0].resize(pos_[0].size());
  }
  // The readings of step k (each call draws the noise anew: call once per step).
  void Sense() {
    std::normal_distribution<double> noise(0, 20);
    for (size_t i = 0; i < pos_[0].size(); ++i)
      val_[0][i] = 3000 * std::exp(-(pos_[0][i] - Eigen::Vector2d(1.8, 1.9)).squaredNorm() / 0.3) + noise(rng_);
  }
  void Move(const MissionPipeline& p) {
    for (size_t i = 0; i < pos_[0].size(); ++i)
      pos_[0][i] = MoveToward(pos_[0][i], p.waypoints()[0][i], o_.agent_speed_m_s, o_.ts_s);
  }
  std::vector<std::vector<Eigen::Vector2d>> pos_;
  std::vector<std::vector<double>> val_;

 private:
  LoopOptions o_;
  std::mt19937_64 rng_;
};

TEST(MissionPipeline, ACheckpointSteppedOnTheSameReadingsStaysEqualToTheBit) {
  const LoopOptions o = EnsembleMission();
  MissionPipeline a(o);
  Mission m(o);
  for (int k = 0; k < 20; ++k) {
    m.Sense();
    a.Step(k, m.pos_, m.val_, nullptr);
    m.Move(a);
  }
  MissionPipeline b(a);  // the checkpoint
  ASSERT_EQ(a.Digest(), b.Digest());
  MissionPipeline c(a);  // a replica that will miss one reading
  for (int k = 20; k < 40; ++k) {
    m.Sense();
    a.Step(k, m.pos_, m.val_, nullptr);
    b.Step(k, m.pos_, m.val_, nullptr);
    std::vector<std::vector<double>> missed = m.val_;
    if (k == 25) missed[0][2] = NAN;
    c.Step(k, m.pos_, missed, nullptr);
    ASSERT_EQ(a.Digest(), b.Digest()) << "step " << k;
    EXPECT_EQ(a.FusedTheta(), b.FusedTheta()) << "step " << k;
    EXPECT_EQ(a.waypoints()[0], b.waypoints()[0]) << "step " << k;
    if (k >= 25) EXPECT_NE(a.Digest(), c.Digest()) << "step " << k << ": a missed reading must show";
    m.Move(a);
  }
}

TEST(MissionPipeline, RestoringACheckpointAndReplayingGivesTheOriginalBack) {
  const LoopOptions o = EnsembleMission();
  MissionPipeline a(o);
  Mission m(o);
  std::vector<std::vector<std::vector<Eigen::Vector2d>>> pos;
  std::vector<std::vector<std::vector<double>>> val;
  MissionPipeline checkpoint(o);
  for (int k = 0; k < 30; ++k) {
    m.Sense();
    pos.push_back(m.pos_);
    val.push_back(m.val_);
    a.Step(k, m.pos_, m.val_, nullptr);
    if (k == 14) checkpoint = a;
    m.Move(a);
  }
  const uint64_t after = a.Digest();
  const ThetaVec theta = a.FusedTheta();
  a = checkpoint;  // back to the state after step 14
  ASSERT_NE(a.Digest(), after);
  for (int k = 15; k < 30; ++k) a.Step(k, pos[k], val[k], nullptr);
  EXPECT_EQ(a.Digest(), after);
  EXPECT_EQ(a.FusedTheta(), theta);
}

}  // namespace
}  // namespace coplan
