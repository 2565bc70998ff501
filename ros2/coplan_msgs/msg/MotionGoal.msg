# coplan MotionGoal: made by tools/ros2_msgs.py from idl/coplan.idl (do not edit; run the script).
# Where the agent wants its robot (agent -> the robot's controller), once per step.
int32 agent_id
int32 step  # k+1: the step the robot should be there at
int64 stamp_ns  # when it was sent
float64 x_m
float64 y_m
float64 speed_limit_m_s  # no faster than this, m/s
