add_executable(coplan-topic topic/main.cpp topic/topic_tool.cpp)
target_link_libraries(coplan-topic PRIVATE coplan_node)
