# Gains of the fontsm_integral controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_integral --scenario nominal --budget 200 --seed 1 --out config/gains/fontsm_integral.yaml
# Tuned on scenario 'nominal' with seed 1 and 200 runs: objective 0.1204 at the start gains -> 9.899e-05;
# RMSE [5.74e-05, 0.0001261] rad, chattering [1.084, 0.363] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_integral:
      mbar: [0.0206642, 0.00661953]
      a: [23.092, 23.092]
      lambda: [0.785047, 0.785047]
      b: [0.872637, 0.872637]
      k1: [232.69, 232.69]
      k2: [0.277574, 0.277574]
      gamma: [0.189053, 0.189053]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
