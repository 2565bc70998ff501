# coplan Waypoint: made by tools/ros2_msgs.py from idl/coplan.idl (do not edit; run the script).
# Next target of one agent (planner -> agent).
int32 agent_id
int32 formation_id
int32 step  # k+1: where the agent should be at t_{k+1}
int64 stamp_ns
float64 x_m
float64 y_m
float64 max_speed_m_s  # speed limit for this leg, m/s
