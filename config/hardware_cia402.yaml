# Worked example: the 2-DoF cable arm on two CiA 402 drives (Maxon EPOS4 class) in cyclic
# synchronous torque mode: motor with a 4096-count encoder (16384 increments per turn after
# quadrature), 33:1 gearhead and a 2:1 cable pulley. `ros2 launch cfontsm_ros hardware.launch.py
# bridge_params:=.../hardware_cia402.yaml`. Values under /** are read by `bridge` and
# `drive_emulator` alike.
/**:
  ros__parameters:
    protocol: cia402
    can:
      interface: socketcan
      channel: can0
      bitrate: 1000000
    joints: [joint1, joint2]
    node_ids: [1, 2]             # CANopen node ids
    direction: [1, 1]
    ratio: [66.0, 66.0]          # gearhead 33 x pulley 2, motor turns per joint turn
    offset: [0.0, 0.0]           # rad, motor side, at joint zero
    drive_timeout_ms: 100        # RPDO1 event timer 0x1400:05: the drive signals EMCY 0x8250 when commands
                                 # stop; set its fault reaction to remove torque (docs/hardware.md, "Safety")
    cia402:
      counts_per_rev: [16384, 16384]                 # 0x6064 increments per motor turn
      velocity_factor: [0.10471976, 0.10471976]      # rad/s per unit of 0x606C (rpm)
      heartbeat_ms: 100          # written to 0x1017; three missed beats are a fault
      eds: ""                    # your drive's EDS file, or "" for the generic objects
      link_counts_per_rev: [524288, 524288]          # 0x60E4:01 increments per joint turn of a link encoder
                                                     # on the drive's second input; read with bridge feedback: both

bridge:
  ros__parameters:
    rate_hz: 1000.0
    torque_limit: [20.0, 10.0]     # N m joint side; written to 0x6072 too (per mille of 0x6076)
    velocity_limit: [6.0, 8.0]     # rad/s joint side: the master watches it, CST does not
    position_lower: [-3.0, -2.5]
    position_upper: [1.0, 2.5]
    command_timeout: 0.02
    clock_skew: 0.005              # s a command's stamp may be ahead of this host's clock
    feedback_timeout: 0.02
    enable_timeout: 1.0
    commanders: [/controller]      # whose motor_torque_cmd is obeyed (fully qualified node names)
    operators: [/cfontsm_demo, /_ros2cli_requester_std_srvs_SetBool, /_ros2cli_requester_std_srvs_Trigger]
                                   # who may call ~/enable and ~/reset_fault (ros2 service call)

drive_emulator:
  ros__parameters:
    initial_q: [-1.5707963, 0.0]
    cia402:
      rated_torque_mnm: [400, 400]   # 0x6076 the emulated drives report, mN m
