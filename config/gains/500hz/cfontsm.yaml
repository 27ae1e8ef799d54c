# Gains of the cfontsm controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller cfontsm --scenario nominal --scenario slow_loop --scenario payload --rate 500 --budget 150 --seed 1 --out config/gains/500hz/cfontsm.yaml
# Tuned on nominal, slow_loop, payload (worst of them) with seed 1 and 150 evaluations: objective 0.03006 at the start -> 0.0008758;
# worst scenario: RMSE [0.0004247, 0.0013206] rad, chattering [0.516, 0.114] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    cfontsm:
      mbar: [0.0337583, 0.00753735]
      a1: [0.0878311, 0.0878311]
      lambda1: [0.453996, 0.453996]
      b1: [0.81952, 0.81952]
      a2: [3.89288, 3.89288]
      lambda2: [0.902035, 0.902035]
      b2: [0.720205, 0.720205]
      k1: [33.0177, 33.0177]
      k2: [0.128363, 0.128363]
      gamma: [0.497119, 0.497119]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
