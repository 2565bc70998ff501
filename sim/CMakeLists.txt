coplan_core_library(coplan_sim_core core/src/closed_loop.cpp)
target_include_directories(coplan_sim_core PUBLIC core/include)
target_link_libraries(coplan_sim_core PUBLIC coplan_mission)

add_library(coplan_sim_app STATIC app/sim_app.cpp)
target_include_directories(coplan_sim_app PUBLIC app)
target_link_libraries(coplan_sim_app PUBLIC coplan_config coplan_io coplan_sim_core)
add_executable(coplan-sim app/main.cpp)
target_link_libraries(coplan-sim PRIVATE coplan_sim_app)
