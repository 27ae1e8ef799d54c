# Gains of the cfontsm controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller cfontsm --family train --optimizer sobol-nm --budget 150 --seed 2 --gains F --out config/gains/family/cfontsm.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 2 and 150 evaluations: objective 0.0744 at the start -> 0.002838;
# worst plant: RMSE [0.0013427, 0.0021447] rad, chattering [3.885, 1.598] N m, saturated [0.0, 0.0] s.
# Started from F = the 1 kHz default gains (config/gains/cfontsm.yaml); the best of seeds [1, 2, 3].
controller:
  ros__parameters:
    cfontsm:
      mbar: [0.0166067, 0.00703315]
      a1: [0.490799, 0.490799]
      lambda1: [0.432871, 0.432871]
      b1: [0.727255, 0.727255]
      a2: [4.44684, 4.44684]
      lambda2: [0.349634, 0.349634]
      b2: [0.58577, 0.58577]
      k1: [36.0834, 36.0834]
      k2: [5.07813, 5.07813]
      gamma: [0.0806749, 0.0806749]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
