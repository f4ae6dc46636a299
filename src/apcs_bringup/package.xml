<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>apcs_bringup</name>
  <version>0.1.0</version>
  <description>Bring-up of an apcs system: apcs-launch (processes, DDS environment, logs, shutdown) and the scenario node (timed commands and disturbances).</description>
  <maintainer email="apcs-dev@example.org">apcs developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>apcs_acs</exec_depend>
  <exec_depend>apcs_adcs</exec_depend>
  <exec_depend>apcs_bags</exec_depend>
  <exec_depend>apcs_common</exec_depend>
  <exec_depend>apcs_dynamics</exec_depend>
  <exec_depend>apcs_sensors</exec_depend>
  <exec_depend>apcs_viewer</exec_depend>

  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>rclpy</exec_depend>

  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
