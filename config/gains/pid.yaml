# Gains of the pid controller (ROS 2 parameter file; load with --params-file).
# Hand-tuned on the rigid reference arm; to be replaced by `cfontsm tune` output.
controller:
  ros__parameters:
    pid:
      kp: [150.0, 40.0]
      ki: [300.0, 80.0]
      kd: [6.0, 1.5]
      i_clamp: [10.0, 5.0]
      torque_limit: [20.0, 10.0]
