# Worked example: the 2-DoF cable arm on two CubeMars AK80-6 motors in MIT mode, each driving
# its joint through a 2:1 cable pulley. `ros2 launch cfontsm_ros hardware.launch.py`.
# Values under /** are read by both `bridge` and `drive_emulator` (the same wiring).
/**:
  ros__parameters:
    protocol: mit
    can:
      interface: socketcan       # python-can interface; tests use virtual or remote
      channel: can0
      bitrate: 1000000
    joints: [joint1, joint2]
    node_ids: [1, 2]             # motor CAN ids
    direction: [1, -1]           # joint2's motor is mounted mirrored
    ratio: [2.0, 2.0]            # cable pulley only: AK firmware reports the output shaft
    offset: [0.0, 0.0]           # rad, motor side, at joint zero (or zero with ~/set_zero)
    drive_timeout_ms: 100        # the motors' own CAN timeout: set it in the vendor's tool too (no
                                 # MIT frame sets it); without it a stalled bridge leaves torque held
    mit:                         # the AK80-6 table of your firmware version: check it
      position_range: [-12.5, 12.5]  # rad
      velocity_range: [-76.0, 76.0]  # rad/s
      kp_range: [0.0, 500.0]
      kd_range: [0.0, 5.0]
      torque_range: [-12.0, 12.0]    # N m at the motor output
      reply_id: 0                # master id the motors answer to

bridge:
  ros__parameters:
    rate_hz: 1000.0
    torque_limit: [20.0, 10.0]     # N m, joint side (motor side: / ratio)
    velocity_limit: [6.0, 8.0]     # rad/s, joint side: over it is a fault
    position_lower: [-3.0, -2.5]   # rad, soft limits: outside is a fault
    position_upper: [1.0, 2.5]
    command_timeout: 0.02          # s; an older command gives zero torque
    clock_skew: 0.005              # s a command's stamp may be ahead of this host's clock
    feedback_timeout: 0.02         # s; a drive silent this long is a fault
    enable_timeout: 1.0            # s
    commanders: [/controller]      # whose motor_torque_cmd is obeyed (fully qualified node names)
    operators: [/cfontsm_demo, /_ros2cli_requester_std_srvs_SetBool, /_ros2cli_requester_std_srvs_Trigger]
                                   # who may call ~/enable, ~/reset_fault, ~/set_zero (ros2 service call)

drive_emulator:
  ros__parameters:
    initial_q: [-1.5707963, 0.0]   # rad: hanging at rest
