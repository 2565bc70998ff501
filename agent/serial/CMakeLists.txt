# The serial-port sensor drivers of coplan-agent (I/O shells over the pure codecs of agent/core).
add_library(coplan_serial STATIC src/k30_port.cpp)
target_include_directories(coplan_serial PUBLIC include)
target_link_libraries(coplan_serial PUBLIC coplan_agent_core coplan_process)
coplan_layer(coplan_serial 55)
