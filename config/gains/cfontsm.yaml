# Gains of the cfontsm controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller cfontsm --scenario nominal --scenario slow_loop --budget 150 --seed 1 --out config/gains/cfontsm.yaml
# Tuned on nominal, slow_loop (worst of them) with seed 1 and 150 evaluations: objective 0.1734 at the start -> 0.0002209;
# worst scenario: RMSE [9.42e-05, 0.0003314] rad, chattering [1.317, 0.306] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    cfontsm:
      mbar: [0.0331554, 0.00765751]
      a1: [0.116488, 0.116488]
      lambda1: [0.373656, 0.373656]
      b1: [0.758441, 0.758441]
      a2: [9.4285, 9.4285]
      lambda2: [0.841155, 0.841155]
      b2: [0.662618, 0.662618]
      k1: [40.9517, 40.9517]
      k2: [0.168504, 0.168504]
      gamma: [0.512114, 0.512114]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
