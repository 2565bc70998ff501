# coplan Parameters: made by tools/ros2_msgs.py from idl/coplan.idl (do not edit; run the script).
# Identified PDE coefficients of one formation's RLS (fusion -> mapper).
int32 formation_id
int32 step  # theta-hat(k)
int64 stamp_ns
string terms  # comma-separated term names, e.g. "lap,z_x,z_y"
float64[] theta  # one per term, in the term's units (lap: m^2/s, z_x: m/s, z: 1/s)
float64[] cov  # covariance, row-major, size = theta.length^2
float64[] cov_robust  # covariance robust to correlated rows (Newey-West), row-major, same size
uint32 updates  # RLS rows used so far
bool valid
