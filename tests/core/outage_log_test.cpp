#include "coplan/outage_log.hpp"

#include <gtest/gtest.h>

namespace coplan {
namespace {

const std::vector<int> kAgents = {0, 1, 2, 3};

TEST(OutageLog, AStrayMissIsNotAnOutageInRealTime) {
  OutageLog log(3);
  for (int k = 0; k < 20; ++k)
    log.Observe(k, kAgents, k == 3 || k == 9 || k == 10 ? std::vector<int>{2} : std::vector<int>{});
  EXPECT_TRUE(log.outages().empty());
}

TEST(OutageLog, TheLongestOutageIsReportedFromItsFirstMissingStepWithItsReturn) {
  OutageLog log(3);
  // A stray miss at 3, a stall of 4 steps from 20, silent from 50 to 69 (killed, restarted),
  // heard at 70, a stall of 3 steps from 80, heard to the end.
  for (int k = 0; k < 100; ++k) {
    const bool miss = k == 3 || (k >= 20 && k < 24) || (k >= 50 && k < 70) || (k >= 80 && k < 83);
    log.Observe(k, kAgents, miss ? std::vector<int>{2} : std::vector<int>{});
  }
  const auto out = log.outages();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out.at(2).from_step, 50);
  EXPECT_EQ(out.at(2).back_step, 70);
  EXPECT_EQ(out.at(2).outages, 3);
}

TEST(OutageLog, AnOutageGoingOnAtTheEndLastsToTheLastStep) {
  OutageLog log(3);
  // A stall of 5 steps from 10, then killed at 90 (silent to the end at 99): the stall is longer.
  for (int k = 0; k < 100; ++k)
    log.Observe(k, kAgents, (k >= 10 && k < 15) || k >= 90 ? std::vector<int>{1} : std::vector<int>{});
  EXPECT_EQ(log.outages().at(1).from_step, 90);  // 10 steps (90..99) beat 5
  EXPECT_EQ(log.outages().at(1).back_step, -1);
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
