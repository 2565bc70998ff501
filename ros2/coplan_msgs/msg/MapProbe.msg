# coplan MapProbe: made by tools/ros2_msgs.py from idl/coplan.idl (do not edit; run the script).
# Map probe at a formation centre before this step's injection (mapper -> planner).
int32 formation_id
int32 step
int64 stamp_ns
float64 x_m  # probe point (= r_c^k), m
float64 y_m
float64 z_bar  # map value, units
float64 z_bar_x  # map gradient, units/m
float64 z_bar_y
bool has_target  # planner.law = info: target_x/y_m are set (published after the step's analysis)
float64 target_x_m  # where the estimator predicts the most informative reading, m
float64 target_y_m
