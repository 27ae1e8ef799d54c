# Gains of the cfontsm controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller cfontsm --scenario nominal --scenario slow_loop --scenario payload --rate 250 --budget 150 --seed 1 --out config/gains/250hz/cfontsm.yaml
# Tuned on nominal, slow_loop, payload (worst of them) with seed 1 and 150 evaluations: objective 0.1018 at the start -> 0.003301;
# worst scenario: RMSE [0.0011361, 0.005463] rad, chattering [0.166, 0.034] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    cfontsm:
      mbar: [0.0294912, 0.00567533]
      a1: [0.122911, 0.122911]
      lambda1: [0.43473, 0.43473]
      b1: [0.808962, 0.808962]
      a2: [2.7836, 2.7836]
      lambda2: [0.810837, 0.810837]
      b2: [0.760674, 0.760674]
      k1: [27.222, 27.222]
      k2: [0.131525, 0.131525]
      gamma: [0.549252, 0.549252]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
