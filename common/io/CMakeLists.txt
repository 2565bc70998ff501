add_library(coplan_io STATIC src/run_outputs.cpp)
target_include_directories(coplan_io PUBLIC include)
target_link_libraries(coplan_io PUBLIC coplan_sim_core)
