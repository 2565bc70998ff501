# coplan SensorReading: made by tools/ros2_msgs.py from idl/coplan.idl (do not edit; run the script).
# One reading of the robot's sensor (sensor driver -> its agent).
int32 agent_id
int64 stamp_ns  # when the sensor sampled
float64 value  # field units (ppm for CO2), the scenario's (ambient subtracted)
float64 noise_std  # 1-sigma of the reading, field units (0 = the scenario's sensor.noise_std)
bool valid  # false: the driver knows the reading is bad (not used, counted)
