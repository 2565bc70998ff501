// The timing table keeps the order of the step's pipeline (step_budget.hpp): a role's input is
// due after the input of the role before it, and the lockstep waits outlast the waits they wrap.
#include "coplan/step_budget.hpp"

#include <gtest/gtest.h>

namespace coplan {
namespace {

using namespace step_budget;

TEST(StepBudget, PhasesFollowThePipelineWithinOneStep) {
  EXPECT_LT(0.0, kReadingsDue);
  EXPECT_LT(kReadingsDue, kEstimatesDue);  // fusion publishes before the mapper needs it
  EXPECT_LT(kEstimatesDue, kProbesDue);    // mapper probes before the planner needs them
  EXPECT_LT(kProbesDue, kWaypointDue);     // planner's waypoints before the agents move
  EXPECT_LE(kWaypointDue, 1.0);            // within the step
}

TEST(StepBudget, LockstepWaitsOutlastTheWaitsTheyWrap) {
  // The agent waits for its planner longer than the planner waits for a silent mapper.
  EXPECT_GT(kPlannerTimeouts, kMapperTimeouts);
  // For every graph degree up to a 32-agent complete graph: a neighbour is waited for longer
  // than it may itself wait out each of its own neighbours (one timeout each), and the mapper
  // waits for a formation's estimate longer than the taking-over agent waits out its lost
  // neighbour (the ladder failed for degree >= 4 while the take-over wait was a fixed 4).
  for (std::size_t degree = 1; degree <= 31; ++degree) {
    EXPECT_GT(NeighbourTimeouts(degree), static_cast<int>(degree)) << degree;
    EXPECT_GT(TakeoverTimeouts(degree), NeighbourTimeouts(degree)) << degree;
  }
  EXPECT_EQ(TakeoverTimeouts(2), 4);  // ring and line: the wait the multi-host tests were measured with
}

}  // namespace
}  // namespace coplan
