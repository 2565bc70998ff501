add_subdirectory(netsim)
add_executable(coplan-topic topic/main.cpp topic/topic_tool.cpp topic/record_play.cpp)
target_link_libraries(coplan-topic PRIVATE coplan_node_cli coplan_viewer_tap coplan_viewer_record)
add_executable(coplan-discovery discovery/main.cpp)
target_link_libraries(coplan-discovery PRIVATE coplan_node_cli)

# coplan-figures: the plotting script, next to the programs that call it.
file(COPY ${CMAKE_CURRENT_SOURCE_DIR}/figures.py DESTINATION ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
     FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
file(RENAME ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/figures.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/coplan-figures)
