# Gains of the fontsm_derivative controller (ROS 2 parameter file; load with --params-file).
# Hand-tuned on the rigid reference arm; to be replaced by `cfontsm tune` output.
controller:
  ros__parameters:
    fontsm_derivative:
      mbar: [0.06, 0.015]
      a: [5.0, 5.0]
      lambda: [0.2, 0.2]
      b: [0.9, 0.9]
      k1: [20.0, 20.0]
      k2: [10.0, 10.0]
      gamma: [0.5, 0.5]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
