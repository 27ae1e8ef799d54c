# Gains of the fontsm_derivative controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_derivative --scenario nominal --scenario slow_loop --scenario payload --rate 250 --budget 150 --seed 1 --out config/gains/250hz/fontsm_derivative.yaml
# Tuned on nominal, slow_loop, payload (worst of them) with seed 1 and 150 evaluations: objective 0.3316 at the start -> 0.003253;
# worst scenario: RMSE [0.0018221, 0.0046809] rad, chattering [0.118, 0.108] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_derivative:
      mbar: [0.0157957, 0.00694897]
      a: [0.909562, 0.909562]
      lambda: [0.16892, 0.16892]
      b: [0.646708, 0.646708]
      k1: [1.43201, 1.43201]
      k2: [11.7515, 11.7515]
      gamma: [0.622177, 0.622177]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
