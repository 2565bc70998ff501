// The timing table keeps the order of the step's pipeline (step_budget.hpp): a role's input is
// due after the input of the role before it, and the lockstep waits outlast the waits they wrap.
#include <gtest/gtest.h>

#include "coplan/step_budget.hpp"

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
  // The mapper waits for a formation's estimate longer than the taking-over agent waits out its
  // lost neighbour in the default formation (4 agents, graph "all": degree 3).
  EXPECT_GE(kTakeoverTimeouts, NeighbourTimeouts(3));
  EXPECT_EQ(NeighbourTimeouts(2), 3);
}

}  // namespace
}  // namespace coplan
