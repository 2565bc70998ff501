# The DDS command-line options alone (coplan-topic needs no scenario or estimation core).
add_library(coplan_node_cli STATIC src/node_cli.cpp)
target_include_directories(coplan_node_cli PUBLIC include)
target_link_libraries(coplan_node_cli PUBLIC coplan_process coplan_transport)
add_library(coplan_node STATIC src/node.cpp)
target_include_directories(coplan_node PUBLIC include)
target_link_libraries(coplan_node PUBLIC coplan_node_cli coplan_transport coplan_config)
