<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>apcs_reproduce</name>
  <version>0.1.0</version>
  <description>The paper reproduced claim by claim: apcs-reproduce --out DIR (figures, Markdown and JSON report).</description>
  <maintainer email="apcs-dev@example.org">apcs developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>apcs_adcs</exec_depend>
  <exec_depend>apcs_bags</exec_depend>
  <exec_depend>apcs_bringup</exec_depend>
  <exec_depend>apcs_campaign</exec_depend>
  <exec_depend>apcs_common</exec_depend>
  <exec_depend>apcs_dynamics</exec_depend>
  <exec_depend>apcs_structures</exec_depend>

  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
