"""controller + CAN bridge for the real arm: `ros2 launch cfontsm_ros hardware.launch.py`.

Arguments: bridge_params (a hardware YAML, default config/hardware_mit.yaml; see
config/hardware_cia402.yaml), controller_type (default cfontsm; it overrides
config/controller.yaml's), rate_hz (controller and bridge, default 1000.0; `cfontsm check` on the
arm's computer tells what it holds). Both nodes start disabled: enable the bridge (`ros2 service call
/bridge/enable std_srvs/srv/SetBool "{data: true}"`), check its diagnostics, then enable the
controller (`/controller/enable`). See the bring-up checklist in docs/hardware.md. Each process
has the DDS-security enclave docs/security.md names (used only with ROS_SECURITY_ENABLE=true).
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
    # On a robot network: a ROS_DOMAIN_ID of the arm's own, ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET
    # (or LOCALHOST with the controller on this computer), and DDS security enforced
    # (ROS_SECURITY_ENABLE=true, ROS_SECURITY_STRATEGY=Enforce, ROS_SECURITY_KEYSTORE): docs/security.md.
    return LaunchDescription([
        # below 1 kHz the controller takes that rate band's gains; `cfontsm check` tells the rate
        DeclareLaunchArgument("rate_hz", default_value="1000.0"),
        DeclareLaunchArgument("controller_type", default_value="cfontsm"),
        DeclareLaunchArgument("bridge_params", default_value=os.path.join(cfg, "hardware_mit.yaml")),
        Node(package="cfontsm_ros", executable="bridge", name="bridge", output="screen",
             parameters=[LaunchConfiguration("bridge_params"), {"rate_hz": rate}],
             ros_arguments=["--enclave", "/cfontsm_ros/bridge"]),
        Node(package="cfontsm_ros", executable="controller", name="controller", output="screen",
             parameters=[os.path.join(cfg, "controller.yaml"),
                         {"controller_type": LaunchConfiguration("controller_type"), "rate_hz": rate,
                          "autostart": False}],
             ros_arguments=["--enclave", "/cfontsm_ros/controller"]),
    ])
