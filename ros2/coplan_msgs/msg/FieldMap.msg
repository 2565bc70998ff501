# coplan FieldMap: made by tools/ros2_msgs.py from idl/coplan.idl (do not edit; run the script).
# The whole map (mapper -> viewers, recorders). Transient-local: a late viewer gets the latest.
int32 map_id  # 0 = the mapper's; 1 + A = agent A's replica's (the replicated ensemble)
int32 step  # map z-bar(k)
int64 stamp_ns
uint32 nx  # nodes along x
uint32 ny  # nodes along y
float64 x0_m  # position of node (0,0), m
float64 y0_m
float64 dx_m  # node spacing, m
float64 dy_m
string units  # field units, e.g. "ppm"
float32[] values  # nx*ny values, row-major (index j*nx + i), units
float32[] std_values  # per-node standard deviation, same layout (empty: the estimator has none), units
