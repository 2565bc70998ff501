add_library(coplan_node STATIC src/node_cli.cpp src/node.cpp)
target_include_directories(coplan_node PUBLIC include)
target_link_libraries(coplan_node PUBLIC coplan_transport coplan_config)
