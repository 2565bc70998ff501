# The example robot program (docs/DEPLOYING.md, "Bringing your own robot"), built as a user would
# build it: Fast DDS and the types fastddsgen generates from idl/coplan.idl, nothing of coplan's.
add_executable(external_robot external_robot/external_robot.cpp)
target_link_libraries(external_robot PRIVATE coplan_idl_fast)
