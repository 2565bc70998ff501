// SampleAligner (sample_align.hpp): the reading and pose an agent measures with at a sampling
// time, from a robot stack's stamped streams; a stale or missing one is a verdict, never a value.
#include "coplan/sample_align.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace coplan {
namespace {

constexpr double kMaxAge = 0.5;  // s: the staleness limit of these tests

TEST(SampleAligner, TakesTheLatestReadingAtOrBeforeTheSamplingTime) {
  SampleAligner a(kMaxAge, 10);
  a.AddReading({1.0, 410});
  a.AddReading({1.4, 420});
  a.AddReading({1.6, 430});  // after t = 1.5: not for it
  double v = 0;
  ASSERT_EQ(a.ReadingAt(1.5, &v), SampleVerdict::kOk);
  EXPECT_EQ(v, 420);
  ASSERT_EQ(a.ReadingAt(1.4, &v), SampleVerdict::kOk);  // stamped exactly at t
  EXPECT_EQ(v, 420);
}

TEST(SampleAligner, AStaleOrMissingReadingIsAVerdictAndTheValueUntouched) {
  SampleAligner a(kMaxAge, 10);
  double v = -1;
  EXPECT_EQ(a.ReadingAt(1.0, &v), SampleVerdict::kNoSample);
  a.AddReading({1.0, 410});
  EXPECT_EQ(a.ReadingAt(0.9, &v), SampleVerdict::kNoSample);  // only a later one
  EXPECT_EQ(a.ReadingAt(1.0 + kMaxAge + 0.01, &v), SampleVerdict::kStale);
  EXPECT_EQ(v, -1) << "a stale reading must not be reused";
  ASSERT_EQ(a.ReadingAt(1.0 + kMaxAge, &v), SampleVerdict::kOk);  // exactly at the limit
  EXPECT_EQ(v, 410);
  EXPECT_STREQ(VerdictName(SampleVerdict::kStale), "stale");
}

TEST(SampleAligner, PoseIsInterpolatedBetweenBracketingSamplesElseHeldWithinTheLimit) {
  SampleAligner a(kMaxAge, 10);
  a.AddPose({2.0, 1.0, 1.0});
  a.AddPose({2.2, 1.2, 0.8});
  double x = 0, y = 0;
  ASSERT_EQ(a.PoseAt(2.05, &x, &y), SampleVerdict::kOk);
  EXPECT_NEAR(x, 1.05, 1e-12);  // a quarter of the way
  EXPECT_NEAR(y, 0.95, 1e-12);
  ASSERT_EQ(a.PoseAt(2.5, &x, &y), SampleVerdict::kOk);  // after the last: held, not extrapolated
  EXPECT_EQ(x, 1.2);
  EXPECT_EQ(y, 0.8);
  EXPECT_EQ(a.PoseAt(2.2 + kMaxAge + 0.01, &x, &y), SampleVerdict::kStale);
  EXPECT_EQ(a.PoseAt(1.9, &x, &y), SampleVerdict::kNoSample);
}

TEST(SampleAligner, APosesStdIsItsCovariancesWorstDirection) {
  EXPECT_DOUBLE_EQ(PoseStdM(1e-4, 0, 1e-4), 0.01);
  EXPECT_DOUBLE_EQ(PoseStdM(4e-4, 0, 1e-4), 0.02);                  // the larger axis
  EXPECT_NEAR(PoseStdM(1e-4, 1e-4, 1e-4), std::sqrt(2e-4), 1e-15);  // along the diagonal
  EXPECT_EQ(PoseStdM(0, 0, 0), 0.0);                                // exact
  EXPECT_TRUE(std::isnan(PoseStdM(-1e-4, 0, 1e-4)));                // not a covariance
  EXPECT_TRUE(std::isnan(PoseStdM(1e-4, 2e-4, 1e-4)));              // not positive semi-definite
  EXPECT_TRUE(std::isnan(PoseStdM(1e-4, NAN, 1e-4)));
  SampleAligner a(kMaxAge, 10);
  a.AddPose({2.0, 1.0, 1.0, 0.01});
  a.AddPose({2.2, 1.2, 0.8, 0.03});
  double x = 0, y = 0, sd = 0;
  ASSERT_EQ(a.PoseAt(2.05, &x, &y, &sd), SampleVerdict::kOk);
  EXPECT_EQ(sd, 0.03);  // between two samples: the larger std
  ASSERT_EQ(a.PoseAt(2.5, &x, &y, &sd), SampleVerdict::kOk);
  EXPECT_EQ(sd, 0.03);  // held: the held sample's
}

TEST(SampleAligner, LateSamplesAreOrderedAndOldOnesDropped) {
  SampleAligner a(kMaxAge, 1.0);
  a.AddReading({3.0, 3});
  a.AddReading({2.5, 2});  // arrives late
  double v = 0;
  ASSERT_EQ(a.ReadingAt(2.7, &v), SampleVerdict::kOk);
  EXPECT_EQ(v, 2);
  a.AddReading({5.0, 5});  // 3.0 and 2.5 are now more than keep_s before the newest
  EXPECT_EQ(a.ReadingAt(3.1, &v), SampleVerdict::kNoSample);
  a.AddReading({std::nan(""), 9});  // an unstamped sample is ignored
  ASSERT_EQ(a.ReadingAt(5.2, &v), SampleVerdict::kOk);
  EXPECT_EQ(v, 5);
}

TEST(SampleAligner, RefusesAnInvalidLimit) {
  EXPECT_THROW(SampleAligner(0, 1), std::invalid_argument);
  EXPECT_THROW(SampleAligner(1, 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace coplan
