find_package(nlohmann_json REQUIRED)
# coplan-launch by concern: the roles, the processes and their start, fault injection, the
# multi-host namespaces, the security pre-check, the run records, the shared truth, and the
# launcher that ties them.
add_executable(coplan-launch main.cpp launcher.cpp roles.cpp processes.cpp faults.cpp hosts.cpp launch_security.cpp discovery.cpp
               records.cpp shared_truth.cpp robots.cpp observers.cpp)
target_link_libraries(coplan-launch PRIVATE coplan_node coplan_mission_config coplan_io nlohmann_json::nlohmann_json)
add_dependencies(coplan-launch coplan-agent coplan-fusion coplan-mapper coplan-planner coplan-robot-sim coplan-foxglove
                 coplan-topic)
