// runtime.rt_priority's scheduling helpers (common/process realtime_sched.hpp).
#include "coplan/realtime_sched.hpp"

#include <gtest/gtest.h>
#include <sched.h>

namespace coplan {
namespace {

int Policy() { return sched_getscheduler(0); }
int Priority() {
  sched_param p{};
  sched_getparam(0, &p);
  return p.sched_priority;
}

// The thread is put back to SCHED_OTHER when the test ends, whatever it asserted.
struct BackToOther {
  ~BackToOther() {
    sched_param p{};
    sched_setscheduler(0, SCHED_OTHER, &p);
  }
};

TEST(RealtimeSched, FifoIsSetAndWorkOffTheCriticalPathRunsBelowItThenComesBack) {
  const BackToOther restore;
  std::string why;
  if (!SetFifoPriority(5, &why)) GTEST_SKIP() << "SCHED_FIFO not permitted here (" << why << "): needs root or CAP_SYS_NICE";
  EXPECT_EQ(Policy(), SCHED_FIFO);
  EXPECT_EQ(Priority(), 5);
  {
    const OffCriticalPath background(5);
    EXPECT_EQ(Policy(), SCHED_OTHER);
  }
  EXPECT_EQ(Policy(), SCHED_FIFO);
  EXPECT_EQ(Priority(), 5);
  {
    const OffCriticalPath off(0);  // runtime.rt_priority = 0: nothing changes
    EXPECT_EQ(Policy(), SCHED_FIFO);
  }
}

TEST(RealtimeSched, AnImpossiblePriorityIsRefusedWithTheReason) {
  const BackToOther restore;
  std::string why;
  EXPECT_FALSE(SetFifoPriority(1000, &why));
  EXPECT_FALSE(why.empty());
  EXPECT_NE(Policy(), SCHED_FIFO);
}

}  // namespace
}  // namespace coplan
