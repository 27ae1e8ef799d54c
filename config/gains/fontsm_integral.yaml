# Gains of the fontsm_integral controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_integral --scenario nominal --scenario slow_loop --budget 150 --seed 1 --out config/gains/fontsm_integral.yaml
# Tuned on nominal, slow_loop (worst of them) with seed 1 and 150 evaluations: objective 0.1776 at the start -> 0.0002268;
# worst scenario: RMSE [0.0001319, 0.0003102] rad, chattering [0.851, 0.305] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_integral:
      mbar: [0.0184239, 0.00644293]
      a: [0.0954182, 0.0954182]
      lambda: [0.697724, 0.697724]
      b: [0.253113, 0.253113]
      k1: [7.89806, 7.89806]
      k2: [147.635, 147.635]
      gamma: [0.95, 0.95]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
