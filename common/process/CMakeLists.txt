# Process conventions (exit codes, error types, RunMain over CLI11): no coplan dependency.
add_library(coplan_process STATIC src/process.cpp src/line_output.cpp src/realtime_sched.cpp)
target_include_directories(coplan_process PUBLIC include)
coplan_layer(coplan_process 10)
