# Parameters of the cfontsm_ros controller node (ROS 2 parameter file).
# The gains of each controller type default to config/gains/<type>.yaml; override them here as
# <type>.<gain>: [joint1, joint2], or pass that file with a second --params-file.
controller:
  ros__parameters:
    controller_type: cfontsm     # cfontsm | fontsm_integral | fontsm_derivative | tdc_pd | pid
    joints: [joint1, joint2]     # matched by name in joint_states
    rate_hz: 1000.0              # steady wall timer
    state_timeout: 0.02          # s; an older joint state is a fault (zero torque)
    tracking_error_limit: 0.25   # rad; |q_d - q| over it is a fault (following error), 0 = none
    tde_torque: command          # command (this node's own output, as the paper's TDE and every shipped
                                 # gain set but motor_feedback's) | effort (the joint state's)
    autostart: false             # else call ~/enable
    operators: [/cfontsm_demo, /_ros2cli_requester_std_srvs_SetBool, /_ros2cli_requester_std_srvs_Trigger]
                                 # who may call ~/enable (ros2 service call; fully qualified node names)
    reference:                   # built-in reference, blended in from the pose at enable
      amplitude: [0.5, 0.4]      # rad
      frequency_hz: [0.25, 0.4]  # Hz
      phase: [0.0, 0.0]          # rad
      offset: [-1.0, 0.3]        # rad, centre
      ramp_s: 2.0                # s
