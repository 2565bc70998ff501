# The whole mission in one process: the layout and every role's core options (LoopOptions), as
# the in-process loop and the launcher's check of a scenario need them; the pipeline of one step
# (mission_pipeline.hpp) that coplan-sim and every replicated agent run.
coplan_core_library(coplan_mission src/mission.cpp src/mission_pipeline.cpp)
target_include_directories(coplan_mission PUBLIC include)
target_link_libraries(coplan_mission PUBLIC coplan_mission_layout coplan_fusion_core coplan_mapper_core
                      coplan_planner_core coplan_agent_core)
coplan_layer(coplan_mission 70)
