# coplan ReplicaHistory: made by tools/ros2_msgs.py from idl/coplan.idl (do not edit; run the script).
# The readings a replica used, steps 0..step, in canonical order (the reference -> a restarted
# agent that asked, ReplicaDigest.wants_history): replayed, they give its replica back.
int32 for_agent  # the agent that asked
int32 from_agent  # the sender
int32 step  # the last step covered
int64 stamp_ns
int32[] steps  # per reading, ascending
int32[] agents  # whose reading
float64[] x_m
float64[] y_m
float64[] value  # as read (0 when not valid)
float64[] noise_std
int32[] valid  # 1: the value is to be used, 0: not
