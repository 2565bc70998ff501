# coplan AgentStatus: made by tools/ros2_msgs.py from idl/coplan.idl (do not edit; run the script).
# Agent health and position (agent -> anyone), once per step.
int32 agent_id
int32 formation_id
int32 step
int64 stamp_ns
float64 x_m  # current position, m
float64 y_m
float64 speed_limit_m_s  # configured speed limit, m/s
uint32 rejected_waypoints  # waypoints refused on reception or outside the domain
uint32 missed_steps  # steps with no waypoint in time (realtime mode)
uint8 health  # 0 ok, 1 degraded, 2 failed (both reserved), 3 rejoining (wait for it again)
