"""controller + CAN bridge for the real arm: `ros2 launch cfontsm_ros hardware.launch.py`.

Arguments: bridge_params (a hardware YAML, default config/hardware_mit.yaml; see
config/hardware_cia402.yaml), controller_type (default cfontsm; it overrides
config/controller.yaml's). Both nodes start disabled: enable the bridge (`ros2 service call
/bridge/enable std_srvs/srv/SetBool "{data: true}"`), check its diagnostics, then enable the
controller (`/controller/enable`). See the README's hardware checklist. Each process has the
DDS-security enclave docs/security.md names (used only with ROS_SECURITY_ENABLE=true).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription


def generate_launch_description():
    cfg = os.path.join(get_package_share_directory("cfontsm_ros"), "config")
    # On a robot network: a ROS_DOMAIN_ID of the arm's own, ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET
    # (or LOCALHOST with the controller on this computer), and DDS security enforced
    # (ROS_SECURITY_ENABLE=true, ROS_SECURITY_STRATEGY=Enforce, ROS_SECURITY_KEYSTORE): docs/security.md.
    return LaunchDescription([
        DeclareLaunchArgument("controller_type", default_value="cfontsm"),
        DeclareLaunchArgument("bridge_params", default_value=os.path.join(cfg, "hardware_mit.yaml")),
        Node(package="cfontsm_ros", executable="bridge", name="bridge", output="screen",
             parameters=[LaunchConfiguration("bridge_params")], ros_arguments=["--enclave", "/cfontsm_ros/bridge"]),
        Node(package="cfontsm_ros", executable="controller", name="controller", output="screen",
             parameters=[os.path.join(cfg, "controller.yaml"),
                         {"controller_type": LaunchConfiguration("controller_type"), "autostart": False}],
             ros_arguments=["--enclave", "/cfontsm_ros/controller"]),
    ])
