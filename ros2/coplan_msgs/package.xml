<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- coplan's wire types as ROS 2 messages. msg/*.msg are made from idl/coplan.idl by
     tools/ros2_msgs.py (a test checks they are current); docs/DEPLOYING.md, "ROS 2". -->
<package format="3">
  <name>coplan_msgs</name>
  <version>0.1.0</version>
  <description>The messages of a coplan mission (readings, estimates, parameters, maps, waypoints, robot seams)</description>
  <maintainer email="coplan@localhost">coplan</maintainer>
  <license>see the coplan repository</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
