# Gains of the fontsm_derivative controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_derivative --scenario nominal --scenario slow_loop --scenario payload --rate 500 --budget 150 --seed 1 --out config/gains/500hz/fontsm_derivative.yaml
# Tuned on nominal, slow_loop, payload (worst of them) with seed 1 and 150 evaluations: objective 0.1882 at the start -> 0.001278;
# worst scenario: RMSE [0.0007497, 0.0018025] rad, chattering [0.235, 0.123] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_derivative:
      mbar: [0.0109684, 0.00500531]
      a: [32.2504, 32.2504]
      lambda: [0.0696803, 0.0696803]
      b: [0.824233, 0.824233]
      k1: [4.15089, 4.15089]
      k2: [0.330142, 0.330142]
      gamma: [0.318564, 0.318564]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
