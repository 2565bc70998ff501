# The mission's layout (what every process knows whatever its role: the clock, the formations,
# the fusion mode and its graph, liveness and wait budgets): a pure core below the roles' cores,
# and its mapping from a scenario.
coplan_core_library(coplan_mission_layout src/mission_layout.cpp src/comm_graph.cpp src/peer_watch.cpp)
target_include_directories(coplan_mission_layout PUBLIC include)
target_link_libraries(coplan_mission_layout PUBLIC coplan_common_core)
coplan_layer(coplan_mission_layout 30)

add_library(coplan_layout_config STATIC config/src/layout_config.cpp)
target_include_directories(coplan_layout_config PUBLIC config/include)
target_link_libraries(coplan_layout_config PUBLIC coplan_mission_layout coplan_config)
coplan_layer(coplan_layout_config 45)
