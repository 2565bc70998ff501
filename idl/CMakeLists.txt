# The IDL is the one wire contract; code for both vendors is generated at build time into
# separate directories (both generators name their header coplan.h).
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(CycloneDDS REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(COPLAN_IDL ${CMAKE_CURRENT_SOURCE_DIR}/coplan.idl)
set(FAST_OUT ${CMAKE_CURRENT_BINARY_DIR}/fast)
set(FAST_GEN ${FAST_OUT}/coplan.cxx ${FAST_OUT}/coplan.h ${FAST_OUT}/coplanPubSubTypes.cxx ${FAST_OUT}/coplanPubSubTypes.h)
add_custom_command(OUTPUT ${FAST_GEN}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FAST_OUT}
  COMMAND ${FASTDDSGEN} -replace -d ${FAST_OUT} ${COPLAN_IDL} > ${FAST_OUT}/fastddsgen.log 2>&1
  DEPENDS ${COPLAN_IDL}
  COMMENT "fastddsgen coplan.idl")
add_library(coplan_idl_fast STATIC ${FAST_GEN})
target_include_directories(coplan_idl_fast PUBLIC ${FAST_OUT})
target_link_libraries(coplan_idl_fast PUBLIC fastcdr fastrtps)
set_target_properties(coplan_idl_fast PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(coplan_idl_fast PRIVATE -w)
coplan_layer(coplan_idl_fast 15)

idlc_generate(TARGET coplan_idl_cyclone_gen FILES ${COPLAN_IDL})  # into this binary dir
add_library(coplan_idl_cyclone INTERFACE)
target_link_libraries(coplan_idl_cyclone INTERFACE coplan_idl_cyclone_gen CycloneDDS::ddsc)

# --naming ros2 (transport.hpp, Naming): the DDS types ROS 2 gives ros2/coplan_msgs, made from its
# .msg files (themselves made from coplan.idl by tools/ros2_msgs.py) and compiled by both vendors'
# generators: modules coplan_msgs::msg::dds_, types <Type>_, keyless.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
file(GLOB ROS2_MSG_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/ros2/coplan_msgs/msg/*.msg)
set(ROS2_IDL ${CMAKE_CURRENT_BINARY_DIR}/coplan_msgs.idl)
add_custom_command(OUTPUT ${ROS2_IDL}
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/ros2_msgs.py --dds-idl ${ROS2_IDL}
  DEPENDS ${ROS2_MSG_FILES} ${PROJECT_SOURCE_DIR}/tools/ros2_msgs.py
  COMMENT "coplan_msgs.idl from ros2/coplan_msgs/msg")
add_custom_target(coplan_ros2_idl DEPENDS ${ROS2_IDL})
# Each message's ROS 2 type hash (RIHS01), announced in the endpoints' USER_DATA (qos.cpp).
set(ROS2_HASHES ${CMAKE_CURRENT_BINARY_DIR}/ros2_hash/coplan_msgs_type_hash.inc)
add_custom_command(OUTPUT ${ROS2_HASHES}
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/ros2_msgs.py --type-hashes ${ROS2_HASHES}
  DEPENDS ${ROS2_MSG_FILES} ${PROJECT_SOURCE_DIR}/tools/ros2_msgs.py
  COMMENT "coplan_msgs_type_hash.inc from ros2/coplan_msgs/msg")
add_custom_target(coplan_ros2_type_hash DEPENDS ${ROS2_HASHES})
set(FAST_ROS2_OUT ${CMAKE_CURRENT_BINARY_DIR}/fast_ros2)
set(FAST_ROS2_GEN ${FAST_ROS2_OUT}/coplan_msgs.cxx ${FAST_ROS2_OUT}/coplan_msgs.h
  ${FAST_ROS2_OUT}/coplan_msgsPubSubTypes.cxx ${FAST_ROS2_OUT}/coplan_msgsPubSubTypes.h)
add_custom_command(OUTPUT ${FAST_ROS2_GEN}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FAST_ROS2_OUT}
  COMMAND ${FASTDDSGEN} -replace -d ${FAST_ROS2_OUT} ${ROS2_IDL} > ${FAST_ROS2_OUT}/fastddsgen.log 2>&1
  DEPENDS ${ROS2_IDL}
  COMMENT "fastddsgen coplan_msgs.idl")
add_library(coplan_idl_ros2_fast STATIC ${FAST_ROS2_GEN})
target_include_directories(coplan_idl_ros2_fast PUBLIC ${FAST_ROS2_OUT})
target_link_libraries(coplan_idl_ros2_fast PUBLIC fastcdr fastrtps)
set_target_properties(coplan_idl_ros2_fast PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(coplan_idl_ros2_fast PRIVATE -w)
coplan_layer(coplan_idl_ros2_fast 15)

idlc_generate(TARGET coplan_idl_ros2_cyclone_gen FILES ${ROS2_IDL})
add_library(coplan_idl_ros2_cyclone INTERFACE)
target_link_libraries(coplan_idl_ros2_cyclone INTERFACE coplan_idl_ros2_cyclone_gen CycloneDDS::ddsc)

# The ROS 2 standard messages (ros2_std.idl: nav_msgs/Odometry, geometry_msgs/Twist,
# olfaction_msgs/GasSensor, nav_msgs/OccupancyGrid and what they hold), for the robots' ROS 2
# seams and the map for ROS 2 tools, compiled by both vendors' generators.
set(STD_IDL ${CMAKE_CURRENT_SOURCE_DIR}/ros2_std.idl)
set(FAST_STD_OUT ${CMAKE_CURRENT_BINARY_DIR}/fast_std)
set(FAST_STD_GEN ${FAST_STD_OUT}/ros2_std.cxx ${FAST_STD_OUT}/ros2_std.h
  ${FAST_STD_OUT}/ros2_stdPubSubTypes.cxx ${FAST_STD_OUT}/ros2_stdPubSubTypes.h)
add_custom_command(OUTPUT ${FAST_STD_GEN}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FAST_STD_OUT}
  COMMAND ${FASTDDSGEN} -replace -d ${FAST_STD_OUT} ${STD_IDL} > ${FAST_STD_OUT}/fastddsgen.log 2>&1
  DEPENDS ${STD_IDL}
  COMMENT "fastddsgen ros2_std.idl")
add_library(coplan_idl_std_fast STATIC ${FAST_STD_GEN})
target_include_directories(coplan_idl_std_fast PUBLIC ${FAST_STD_OUT})
target_link_libraries(coplan_idl_std_fast PUBLIC fastcdr fastrtps)
set_target_properties(coplan_idl_std_fast PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(coplan_idl_std_fast PRIVATE -w)
coplan_layer(coplan_idl_std_fast 15)

idlc_generate(TARGET coplan_idl_std_cyclone_gen FILES ${STD_IDL})
add_library(coplan_idl_std_cyclone INTERFACE)
target_link_libraries(coplan_idl_std_cyclone INTERFACE coplan_idl_std_cyclone_gen CycloneDDS::ddsc)
