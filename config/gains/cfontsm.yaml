# Gains of the cfontsm controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller cfontsm --scenario nominal --budget 200 --seed 1 --out config/gains/cfontsm.yaml
# Tuned on scenario 'nominal' with seed 1 and 200 runs: objective 0.1056 at the start gains -> 0.0001398;
# RMSE [5.68e-05, 0.0001978] rad, chattering [2.075, 0.421] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    cfontsm:
      mbar: [0.0354371, 0.00789517]
      a1: [1.47186, 1.47186]
      lambda1: [0.218276, 0.218276]
      b1: [0.617981, 0.617981]
      a2: [77.8667, 77.8667]
      lambda2: [0.180033, 0.180033]
      b2: [0.566948, 0.566948]
      k1: [24.2392, 24.2392]
      k2: [0.246961, 0.246961]
      gamma: [0.301474, 0.301474]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
