# Parameters of the cfontsm_ros controller node (ROS 2 parameter file).
# The gains of each controller type are in config/gains/<type>.yaml.
controller:
  ros__parameters:
    controller_type: cfontsm
    joints: [joint1, joint2]
    rate_hz: 1000.0
