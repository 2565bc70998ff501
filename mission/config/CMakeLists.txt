# The whole mission from a scenario: every role's options composed and checked together.
add_library(coplan_mission_config STATIC src/mission_config.cpp)
target_include_directories(coplan_mission_config PUBLIC include)
target_link_libraries(coplan_mission_config PUBLIC coplan_mission coplan_layout_config coplan_agent_config
                      coplan_fusion_config coplan_mapper_config coplan_planner_config)
coplan_layer(coplan_mission_config 75)
