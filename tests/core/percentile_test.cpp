// The one percentile rule (nearest rank), which bench/_lib.py's pct also follows
// (tests/bench/percentile_test.py asserts the same cases there).
#include "coplan/percentile.hpp"

#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

namespace coplan {
namespace {

TEST(Percentile, IsTheNearestRank) {
  std::vector<double> v(24);
  std::iota(v.begin(), v.end(), 1.0);  // 1..24, shuffled below: the rule sorts
  std::reverse(v.begin(), v.end());
  EXPECT_EQ(Percentile(v, 50), 12);  // the 12th of 24, not the mean of the 12th and 13th
  EXPECT_EQ(Percentile(v, 90), 22);  // ceil(0.9 * 24) = 22
  EXPECT_EQ(Percentile(v, 99), 24);
  EXPECT_EQ(Percentile(v, 100), 24);
  EXPECT_EQ(Percentile(v, 0), 1);
  std::vector<double> one = {7.5};
  EXPECT_EQ(Percentile(one, 90), 7.5);
  std::vector<double> none;
  EXPECT_TRUE(std::isnan(Percentile(none, 50)));
}

}  // namespace
}  // namespace coplan
