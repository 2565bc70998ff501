coplan_core_library(coplan_planner_core core/src/planner.cpp)
target_include_directories(coplan_planner_core PUBLIC core/include)
target_link_libraries(coplan_planner_core PUBLIC coplan_fusion_core)

add_executable(coplan-planner node/main.cpp node/planner_node.cpp)
target_link_libraries(coplan-planner PRIVATE coplan_node coplan_planner_core)
