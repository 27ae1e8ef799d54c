# Gains of the fontsm_derivative controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_derivative --scenario nominal --scenario slow_loop --budget 150 --seed 1 --out config/gains/fontsm_derivative.yaml
# Tuned on nominal, slow_loop (worst of them) with seed 1 and 150 evaluations: objective 0.7876 at the start -> 0.0004985;
# worst scenario: RMSE [0.0002436, 0.0007417] rad, chattering [0.876, 0.301] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_derivative:
      mbar: [0.0144201, 0.005]
      a: [100.0, 100.0]
      lambda: [0.0855836, 0.0855836]
      b: [0.929534, 0.929534]
      k1: [2.89568, 2.89568]
      k2: [1.01684, 1.01684]
      gamma: [0.447603, 0.447603]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
