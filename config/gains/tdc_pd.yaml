# Gains of the tdc_pd controller (ROS 2 parameter file; load with --params-file).
# Hand-tuned on the rigid reference arm; to be replaced by `cfontsm tune` output.
controller:
  ros__parameters:
    tdc_pd:
      mbar: [0.06, 0.015]
      kp: [400.0, 400.0]
      kd: [40.0, 40.0]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
