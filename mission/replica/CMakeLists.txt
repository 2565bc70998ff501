# A replica of the whole estimator over DDS (the replicated ensemble): what every coplan-agent
# runs, and coplan-mapper as the mission's optional recorder.
find_package(nlohmann_json REQUIRED)
add_library(coplan_mission_replica STATIC src/replica_link.cpp src/replica_history.cpp)
target_include_directories(coplan_mission_replica PUBLIC include)
target_link_libraries(coplan_mission_replica PUBLIC coplan_node coplan_mission_config coplan_mission_record
                      coplan_mapper_wire PRIVATE nlohmann_json::nlohmann_json)
coplan_layer(coplan_mission_replica 80)
