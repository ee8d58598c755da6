<?xml version="1.0"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.36.0</version>
  <description>The TFMessage of ros2/geometry2's tf2_msgs (Jazzy), the same definition and so the same type
    hash, built here because no ROS 2 wheel ships it: /tf and /tf_static of this graph are read by tf2,
    RViz and Foxglove as theirs.</description>
  <maintainer email="maintainers@example.org">uav-risk maintainers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>geometry_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export><build_type>ament_cmake</build_type></export>
</package>
