# Gains of the fontsm_integral controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_integral --scenario nominal --budget 200 --seed 1 --out config/gains/fontsm_integral.yaml
# Tuned on scenario 'nominal' with seed 1 and 200 runs: objective 0.03352 at the start gains -> 7.791e-05;
# RMSE [5.21e-05, 8.85e-05] rad, chattering [1.043, 0.477] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_integral:
      mbar: [0.0184559, 0.00803443]
      a: [11.4541, 11.4541]
      lambda: [0.762319, 0.762319]
      b: [0.778946, 0.778946]
      k1: [276.355, 276.355]
      k2: [0.186391, 0.186391]
      gamma: [0.174348, 0.174348]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
