# Gains of the fontsm_derivative controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_derivative --scenario nominal --budget 200 --seed 1 --out config/gains/fontsm_derivative.yaml
# Tuned on scenario 'nominal' with seed 1 and 200 runs: objective 0.7287 at the start gains -> 0.0001099;
# RMSE [5.33e-05, 0.0001492] rad, chattering [1.389, 0.338] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_derivative:
      mbar: [0.0257218, 0.00618372]
      a: [10.6851, 10.6851]
      lambda: [0.111932, 0.111932]
      b: [0.857247, 0.857247]
      k1: [160.881, 160.881]
      k2: [2.91419, 2.91419]
      gamma: [0.878308, 0.878308]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
