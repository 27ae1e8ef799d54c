# Parameters of the sim_plant node: the reference cable-driven arm (our values; the paper's
# are not available), its actuator and encoders. ROS 2 parameter file.
sim_plant:
  ros__parameters:
    joints: [joint1, joint2]
    rate_hz: 1000.0              # plant step and joint_states rate
    command_timeout: 0.02        # s; an older motor_torque_cmd counts as zero torque
    torque_limit: [20.0, 10.0]   # N m, joint side
    initial_q: [-1.5708, 0.0]    # rad, hanging at rest (stable with zero torque)
    payload: 0.0                 # kg at the tip of link 2
    stiffness_scale: 1.0         # times Ks = (800, 500) N m/rad
    friction_scale: 1.0          # times Fc = (0.3, 0.2) N m and Fv = (0.1, 0.08) N m s/rad
    inertia_scale: 1.0           # times link masses, inertias and J = (0.02, 0.015) kg m^2
    encoder_resolution_deg: 0.009
    noise_std_deg: 0.0
    seed: 0
    commanders: [/controller]    # whose motor_torque_cmd is applied (fully qualified node names)
    operators: [/cfontsm_demo, /_ros2cli_requester_std_srvs_SetBool, /_ros2cli_requester_std_srvs_Trigger]
                                 # who may call ~/reset (ros2 service call)
