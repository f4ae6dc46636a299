<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>apcs_bags</name>
  <version>0.1.0</version>
  <description>Recording, replay and offline analysis of apcs runs (rosbag2 bags through rosbags).</description>
  <maintainer email="apcs-dev@example.org">apcs developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>apcs_common</exec_depend>
  <exec_depend>apcs_dynamics</exec_depend>

  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <!-- /tf and /tf_static in bags: written with rosbags' TFMessage type, read by ROS tools -->
  <exec_depend>tf2_msgs</exec_depend>

  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <!-- mcap and zstandard (apcs-bag-salvage) have no rosdep key: pip, pinned in requirements.txt -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
