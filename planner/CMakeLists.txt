coplan_core_library(coplan_planner_core core/src/planner.cpp)
target_include_directories(coplan_planner_core PUBLIC core/include)
target_link_libraries(coplan_planner_core PUBLIC coplan_fusion_core)
coplan_layer(coplan_planner_core 54)

# The role's options from a scenario.
add_library(coplan_planner_config STATIC config/src/planner_config.cpp)
target_include_directories(coplan_planner_config PUBLIC config/include)
target_link_libraries(coplan_planner_config PUBLIC coplan_planner_core coplan_layout_config)
coplan_layer(coplan_planner_config 60)

add_executable(coplan-planner node/main.cpp node/planner_node.cpp)
target_link_libraries(coplan-planner PRIVATE coplan_node coplan_planner_config coplan_fusion_wire)
