<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cfontsm_ros</name>
  <version>0.1.0</version>
  <description>
    TDE-based continuous fractional-order nonsingular terminal sliding mode (CFONTSM) control
    for a 2-DoF cable-driven arm: a ROS-free control core (streaming fractional operators, TDE,
    CFONTSM and baselines), a cable-driven plant model with an offline comparison and tuner, the
    controller and sim_plant nodes, and a CAN bridge (MIT mode and CiA 402) with a drive emulator.
  </description>
  <maintainer email="maintainers@cfontsm-ros.invalid">cfontsm_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-can</exec_depend>
  <exec_depend>canopen-pip</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <!-- python-can-remote (the websocket relay of a virtual CAN bus, for the emulated drives in
       another process) has no rosdep key: pip installs it (see the README) -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-pytest-xdist</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
