coplan_core_library(coplan_agent_core core/src/sensor.cpp core/src/k30.cpp core/src/sample_align.cpp core/src/tracking.cpp)
target_include_directories(coplan_agent_core PUBLIC core/include)
target_link_libraries(coplan_agent_core PUBLIC coplan_common_core)
coplan_layer(coplan_agent_core 50)

# The role's options from a scenario.
add_library(coplan_agent_config STATIC config/src/agent_config.cpp)
target_include_directories(coplan_agent_config PUBLIC config/include)
target_link_libraries(coplan_agent_config PUBLIC coplan_agent_core coplan_config coplan_wire)
coplan_layer(coplan_agent_config 60)

# An agent in consensus mode is its formation's fusion and, when the planner is lost, its planner;
# with the replicated ensemble it runs the whole mission pipeline (its replica) and plans for itself.
add_executable(coplan-agent node/main.cpp node/agent_node.cpp node/consensus_link.cpp node/robot_link.cpp)
find_package(nlohmann_json REQUIRED)
target_link_libraries(coplan-agent PRIVATE coplan_node coplan_agent_config coplan_fusion_config coplan_fusion_wire
                      coplan_planner_config coplan_mission_replica coplan_serial
                      nlohmann_json::nlohmann_json)
