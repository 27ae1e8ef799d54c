"""controller + emulated_arm (bridge and emulated drives on a virtual CAN bus, one process):
the hardware path with no hardware. `ros2 launch cfontsm_ros emulated.launch.py protocol:=cia402`.

Arguments: protocol (mit | cia402: which config/hardware_<protocol>.yaml), feedback (link |
motor: what the emulated encoders see), controller_type, rate_hz (controller and bridge, default
1000.0). Enable /bridge/enable, then
/controller/enable.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def generate_launch_description():
    cfg = os.path.join(get_package_share_directory("cfontsm_ros"), "config")
    # a list of substitutions is concatenated (PathJoinSubstitution takes one as a path
    # component only since ros2/launch#838, 2025, which Jazzy may not have)
    hardware = [os.path.join(cfg, "hardware_"), LaunchConfiguration("protocol"), ".yaml"]
    rate = ParameterValue(LaunchConfiguration("rate_hz"), value_type=float)
    return LaunchDescription([
        # below 1 kHz the controller takes that rate band's gains; `cfontsm check` tells the rate
        DeclareLaunchArgument("rate_hz", default_value="1000.0"),
        DeclareLaunchArgument("protocol", default_value="mit"),
        DeclareLaunchArgument("feedback", default_value="link"),
        DeclareLaunchArgument("controller_type", default_value="cfontsm"),
        # no name=: it would rename both nodes of the process (bridge, drive_emulator), and
        # the hardware file's sections are by those names
        Node(package="cfontsm_ros", executable="emulated_arm", output="screen",
             parameters=[hardware, {"feedback": LaunchConfiguration("feedback"), "rate_hz": rate}],
             ros_arguments=["--enclave", "/cfontsm_ros/emulated_arm"]),
        Node(package="cfontsm_ros", executable="controller", name="controller", output="screen",
             parameters=[os.path.join(cfg, "controller.yaml"),
                         {"controller_type": LaunchConfiguration("controller_type"), "rate_hz": rate,
                          "autostart": False}],
             ros_arguments=["--enclave", "/cfontsm_ros/controller"]),
    ])
