# coplan CenterEstimate: made by tools/ros2_msgs.py from idl/coplan.idl (do not edit; run the script).
# Cooperative KF output at the formation centre (fusion -> mapper, planner).
int32 formation_id
int32 step  # k
int64 stamp_ns
float64 center_x_m  # r_c^k, m
float64 center_y_m
# Local quadratic at (r_c^k, k): z, z_x, z_y (units, units/m), h_xx, h_xy, h_yy (units/m^2).
float64[6] q_now
# The same at (r_c^k, k-1).
float64[6] q_prev
# Covariance of [q_now; q_prev], 12x12, row-major upper triangle (78 values).
float64[78] cov_upper
float64 z_t  # dz/dt at (r_c^k, k), units/s
float64 z_t_std
float64 shift_m  # |r_c^k - r_c^{k-1}|, m (0 when the formation held still)
bool has_prev  # false at the first step (q_prev not yet meaningful)
bool valid
uint32 rejected_readings  # readings left out so far (non-finite or gated)
int32[] lost_agents  # agents of the formation with no reading at this step
uint32 refused_readings  # Measurement samples refused on reception so far (foreign or malformed)
uint32 conflicting_readings  # second readings of an (agent, step) that differ from the first, so far
