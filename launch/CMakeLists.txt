add_executable(coplan-launch main.cpp launcher.cpp)
target_link_libraries(coplan-launch PRIVATE coplan_node)
add_dependencies(coplan-launch coplan-agent coplan-fusion coplan-mapper coplan-planner)
