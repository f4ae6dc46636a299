<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>apcs_campaign</name>
  <version>0.1.0</version>
  <description>Campaigns: Monte Carlo runs and sweeps over uncertain structures on the in-process engine, executed on Dask, with a pointing budget report (apcs-campaign).</description>
  <maintainer email="apcs-dev@example.org">apcs developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>apcs_adcs</exec_depend>
  <exec_depend>apcs_bags</exec_depend>
  <exec_depend>apcs_bringup</exec_depend>
  <exec_depend>apcs_common</exec_depend>
  <exec_depend>apcs_dynamics</exec_depend>

  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <!-- Pip only (no rosdep key in ros/rosdistro rosdep/python.yaml): dask and distributed
       (dask[distributed], the cluster the campaigns run on) and pyarrow (the Parquet results
       table), pinned in requirements.txt; install them with pip -r requirements.txt. -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
