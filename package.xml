<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>virtual_measurement_vehicle</name>
  <version>0.1.0</version>
  <description>Virtual measurement vehicle: a railway vehicle simulated over a known track, an estimator of lateral rail geometry from axle measurements, and a comparator that records to MCAP and scores the inversion per wavelength band.</description>
  <maintainer email="vmv@example.org">vmv developers</maintainer>
  <license>Apache-2.0</license>
  <license file="data/dtu-rsgeo/COPYING.LESSER">LGPL-3.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
