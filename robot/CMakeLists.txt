# coplan-robot-sim: the stand-in robot stack. The unicycle is a pure core; the process
# shell owns DDS, the pty and the clock.
find_package(nlohmann_json REQUIRED)
coplan_core_library(coplan_robot_core core/src/unicycle.cpp)
target_include_directories(coplan_robot_core PUBLIC core/include)
coplan_layer(coplan_robot_core 50)

add_executable(coplan-robot-sim node/main.cpp node/robot_node.cpp node/k30_pty.cpp)
target_link_libraries(coplan-robot-sim PRIVATE coplan_node coplan_robot_core coplan_agent_config nlohmann_json::nlohmann_json)
