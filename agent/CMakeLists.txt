coplan_core_library(coplan_agent_core core/src/sensor.cpp core/src/k30.cpp core/src/sample_align.cpp)
target_include_directories(coplan_agent_core PUBLIC core/include)
target_link_libraries(coplan_agent_core PUBLIC coplan_common_core)

add_executable(coplan-agent node/main.cpp node/agent_node.cpp node/consensus_link.cpp node/robot_link.cpp)
find_package(nlohmann_json REQUIRED)
target_link_libraries(coplan-agent PRIVATE coplan_node coplan_agent_core coplan_serial nlohmann_json::nlohmann_json)
