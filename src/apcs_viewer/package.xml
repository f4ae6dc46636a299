<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>apcs_viewer</name>
  <version>0.1.0</version>
  <description>A run watched live in Foxglove: a foxglove-sdk WebSocket server on loopback.</description>
  <maintainer email="apcs-dev@example.org">apcs developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>apcs_bags</exec_depend>
  <exec_depend>apcs_common</exec_depend>
  <exec_depend>apcs_dynamics</exec_depend>

  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>

  <!-- foxglove-sdk (module foxglove) has no rosdep key: pip, pinned in requirements.txt -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
