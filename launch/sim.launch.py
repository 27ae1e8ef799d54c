"""controller + sim_plant with the shipped parameter files: `ros2 launch cfontsm_ros sim.launch.py`.

Arguments: controller_type (default cfontsm), autostart (default false) and rate_hz (default
1000.0, both nodes); they override config/controller.yaml's, so set them here, not in that file.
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
    rate = ParameterValue(LaunchConfiguration("rate_hz"), value_type=float)
    return LaunchDescription([
        # below 1 kHz the controller takes that rate band's gains; `cfontsm check` tells the rate
        DeclareLaunchArgument("rate_hz", default_value="1000.0"),
        DeclareLaunchArgument("controller_type", default_value="cfontsm"),
        DeclareLaunchArgument("autostart", default_value="false"),
        Node(package="cfontsm_ros", executable="sim_plant", name="sim_plant", output="screen",
             parameters=[os.path.join(cfg, "sim_plant.yaml"), {"rate_hz": rate}],
             ros_arguments=["--enclave", "/cfontsm_ros/sim_plant"]),
        Node(package="cfontsm_ros", executable="controller", name="controller", output="screen",
             parameters=[os.path.join(cfg, "controller.yaml"),
                         {"controller_type": LaunchConfiguration("controller_type"), "rate_hz": rate,
                          "autostart": LaunchConfiguration("autostart")}],
             ros_arguments=["--enclave", "/cfontsm_ros/controller"]),
    ])
