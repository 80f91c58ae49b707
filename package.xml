<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>planetary_monitor</name>
  <version>0.1.0</version>
  <description>Planetary gearbox condition monitoring: a nonlinear lumped-parameter gear model
    (backlash, support clearance, time-varying mesh stiffness), a virtual rig, and a spectral
    comparison of measured against predicted vibration published on /diagnostics.</description>
  <maintainer email="planetary-monitor@example.com">planetary_monitor developers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every module the package imports, under its rosdep key
       (test/test_package_xml.py reads the imports and fails on one not declared here). -->
  <!-- ROS client library, messages and interfaces -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <!-- launch/monitor.launch.py -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <!-- Python libraries (Ubuntu 24.04 packages; -pip keys install from PyPI) -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <!-- fleet re-analysis and the OPC UA bridge; *-pip keys defined in rosdep/planetary_monitor.yaml
       (rosdistro has no key for dask, pyarrow or asyncua) -->
  <exec_depend>python3-dask-pip</exec_depend>
  <exec_depend>python3-pyarrow-pip</exec_depend>
  <exec_depend>python3-asyncua-pip</exec_depend>
  <!-- the OPC UA server checks client certificates against trusted_certificates -->
  <exec_depend>python3-cryptography</exec_depend>
  <!-- Optional, imported only when used: sounddevice (source daq, daq_device sounddevice). -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-mcap-pip</test_depend>
  <test_depend>python3-mcap-ros2-support-pip</test_depend>
  <test_depend>python3-ruff-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
