# coplan ConsensusMsg: made by tools/ros2_msgs.py from idl/coplan.idl (do not edit; run the script).
# One consensus iteration of an agent's share of the cooperative filter (agent <-> agent,
# fusion.mode = consensus): the share's running average of the formation's contributions.
int32 agent_id  # sender
int32 formation_id
int32 step
int32 phase  # 0 centre, 1 gate, 2 information
int32 iteration  # 0..L-1 within the phase
int64 stamp_ns
int32 degree  # sender's live neighbour count (Metropolis weights)
int32 live  # sender's count of live agents in the formation (min-consensus)
float64[21] omega  # average of h h' (6x6 upper triangle, row-major), units^-0
float64[6] q  # average of h z, units
float64[9] mean  # average of the prior means [z, g, H, z_t, g_t]
float64 center_x_m  # average of position - slot offset, m
float64 center_y_m
float64 reading  # average of the readings (first step: initial value), units
float64 usable  # fraction of agents with a usable reading
float64 located  # fraction of agents with a known position
float64 failed  # fraction of agents whose reading failed the gate
