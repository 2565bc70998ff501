# The IDL is the one wire contract; code for both vendors is generated at build time into
# separate directories (both generators name their header coplan.h).
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(CycloneDDS REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

# coplan_idl_targets(FAST CYCLONE IDL FAST_DIR): the IDL's code for both vendors, as two
# libraries: FAST (fastddsgen's, into FAST_DIR) and CYCLONE (idlc's, into this binary dir; an
# interface library whose sources compile into its users).
function(coplan_idl_targets fast cyclone idl fast_dir)
  get_filename_component(stem ${idl} NAME_WE)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${fast_dir})
  set(gen ${out}/${stem}.cxx ${out}/${stem}.h ${out}/${stem}PubSubTypes.cxx ${out}/${stem}PubSubTypes.h)
  add_custom_command(OUTPUT ${gen}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
    COMMAND ${FASTDDSGEN} -replace -d ${out} ${idl} > ${out}/fastddsgen.log 2>&1
    DEPENDS ${idl}
    COMMENT "fastddsgen ${stem}.idl")
  add_library(${fast} STATIC ${gen})
  target_include_directories(${fast} PUBLIC ${out})
  target_link_libraries(${fast} PUBLIC fastcdr fastrtps)
  set_target_properties(${fast} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${fast} PRIVATE -w)
  coplan_layer(${fast} 15)
  idlc_generate(TARGET ${cyclone}_gen FILES ${idl})
  add_library(${cyclone} INTERFACE)
  target_link_libraries(${cyclone} INTERFACE ${cyclone}_gen CycloneDDS::ddsc)
endfunction()

coplan_idl_targets(coplan_idl_fast coplan_idl_cyclone ${CMAKE_CURRENT_SOURCE_DIR}/coplan.idl fast)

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
coplan_idl_targets(coplan_idl_ros2_fast coplan_idl_ros2_cyclone ${ROS2_IDL} fast_ros2)

# The ROS 2 standard messages (ros2_std.idl: nav_msgs/Odometry, geometry_msgs/Twist,
# olfaction_msgs/GasSensor, nav_msgs/OccupancyGrid and what they hold), for the robots' ROS 2
# seams and the map for ROS 2 tools, compiled by both vendors' generators.
coplan_idl_targets(coplan_idl_std_fast coplan_idl_std_cyclone ${CMAKE_CURRENT_SOURCE_DIR}/ros2_std.idl fast_std)
