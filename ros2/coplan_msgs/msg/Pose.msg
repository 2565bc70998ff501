# coplan Pose: made by tools/ros2_msgs.py from idl/coplan.idl (do not edit; run the script).
# Where the robot is (localisation -> its agent), at its own rate.
int32 agent_id
int64 stamp_ns  # the instant the pose is of
float64 x_m  # domain frame (see the conventions above)
float64 y_m
float64 heading_rad  # from +x, counter-clockwise
float64 cov_xx  # position covariance, m^2
float64 cov_xy
float64 cov_yy
bool valid  # false: localisation lost (not used, counted)
