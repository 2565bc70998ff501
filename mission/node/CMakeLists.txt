# What every coplan process shares, whatever its role: its command line, the scenario with the
# mission's layout, the participant, the step clock. A role's process adds its own role's
# options (its config folder).
add_library(coplan_node STATIC src/node.cpp)
target_include_directories(coplan_node PUBLIC include)
target_link_libraries(coplan_node PUBLIC coplan_node_cli coplan_transport coplan_layout_config)
coplan_layer(coplan_node 48)
