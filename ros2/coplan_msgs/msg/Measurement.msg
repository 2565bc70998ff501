# coplan Measurement: made by tools/ros2_msgs.py from idl/coplan.idl (do not edit; run the script).
# One sensor reading of one agent at step k (agent -> fusion).
int32 agent_id  # global agent id (>= 0)
int32 formation_id  # formation the agent belongs to
int32 step  # k
int64 stamp_ns  # time of the reading
float64 x_m  # sensor position r_i^k, m
float64 y_m
float64 value  # reading p_i^k, field units
float64 noise_std  # 1-sigma of the reading, field units
bool valid  # false: sensor fault, value to be ignored
float64 pos_std_m  # 1-sigma of x_m and y_m (a robot's reported pose covariance), m; 0 = exact
