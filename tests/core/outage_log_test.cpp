#include "coplan/outage_log.hpp"

#include <gtest/gtest.h>

namespace coplan {
namespace {

const std::vector<int> kAgents = {0, 1, 2, 3};

TEST(OutageLog, AStrayMissIsNotAnOutageInRealTime) {
  OutageLog log(3);
  for (int k = 0; k < 20; ++k) log.Observe(k, kAgents, k == 3 || k == 9 || k == 10 ? std::vector<int>{2} : std::vector<int>{});
  EXPECT_TRUE(log.outages().empty());
}

TEST(OutageLog, AnOutageIsDatedFromItsFirstMissingStepAndItsReturnRecorded) {
  OutageLog log(3);
  // A stray miss at 3, then silent from 50 to 59, heard at 60, lost again from 80 to the end.
  for (int k = 0; k < 100; ++k) {
    const bool miss = k == 3 || (k >= 50 && k < 60) || k >= 80;
    log.Observe(k, kAgents, miss ? std::vector<int>{2} : std::vector<int>{});
  }
  ASSERT_EQ(log.outages().size(), 1u);
  const auto& o = log.outages().at(2);
  EXPECT_EQ(o.from_step, 50);
  EXPECT_EQ(o.back_step, 60);
  EXPECT_EQ(o.outages, 2);
}

TEST(OutageLog, OneMissingStepIsAnOutageInLockstep) {
  OutageLog log(1);
  log.Observe(0, kAgents, {});
  log.Observe(1, kAgents, {1, 3});
  log.Observe(2, kAgents, {3});
  ASSERT_EQ(log.outages().size(), 2u);
  EXPECT_EQ(log.outages().at(1).from_step, 1);
  EXPECT_EQ(log.outages().at(1).back_step, 2);
  EXPECT_EQ(log.outages().at(3).from_step, 1);
  EXPECT_EQ(log.outages().at(3).back_step, -1);
}

TEST(OutageLog, AgentsOfAnotherFormationAreUntouched) {
  OutageLog log(1);
  log.Observe(0, {0, 1}, {1});
  log.Observe(0, {4, 5}, {});
  log.Observe(1, {4, 5}, {});  // formation 1 says nothing about agent 1
  ASSERT_EQ(log.outages().size(), 1u);
  EXPECT_EQ(log.outages().at(1).back_step, -1);
}

}  // namespace
}  // namespace coplan
