# What a run of the mission pipeline writes (coplan-sim, and every agent of a replicated mission).
add_library(coplan_mission_record STATIC src/pipeline_recorder.cpp)
target_include_directories(coplan_mission_record PUBLIC include)
target_link_libraries(coplan_mission_record PUBLIC coplan_mission coplan_io)
coplan_layer(coplan_mission_record 72)
