# A ROS 2 package (ament_cmake), not part of coplan's own build: copy or link ros2/coplan_msgs
# into a ROS 2 workspace's src/ and run colcon build. msg/*.msg are made from idl/coplan.idl by
# tools/ros2_msgs.py.
cmake_minimum_required(VERSION 3.8)
project(coplan_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

file(GLOB _msgs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg)
list(SORT _msgs)
rosidl_generate_interfaces(${PROJECT_NAME} ${_msgs})

ament_export_dependencies(rosidl_default_runtime)
ament_package()
