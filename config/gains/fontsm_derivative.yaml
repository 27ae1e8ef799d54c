# Gains of the fontsm_derivative controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_derivative --scenario nominal --budget 200 --seed 1 --out config/gains/fontsm_derivative.yaml
# Tuned on scenario 'nominal' with seed 1 and 200 runs: objective 0.5729 at the start gains -> 8.72e-05;
# RMSE [5.73e-05, 9.86e-05] rad, chattering [1.334, 0.521] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_derivative:
      mbar: [0.0235543, 0.00902035]
      a: [5.3726, 5.3726]
      lambda: [0.0933878, 0.0933878]
      b: [0.716403, 0.716403]
      k1: [86.1413, 86.1413]
      k2: [31.4991, 31.4991]
      gamma: [0.882283, 0.882283]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
