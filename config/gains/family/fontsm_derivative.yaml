# Gains of the fontsm_derivative controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_derivative --family train --optimizer sobol-nm --budget 60 --seed 1 --out config/gains/family/fontsm_derivative.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 60 evaluations: objective 0.006011 at the start -> 0.004128;
# worst plant: RMSE [0.0040346, 0.0042166] rad, chattering [0.728, 0.275] N m, saturated [0.0, 0.0] s.
# Started from the gains shipped at 85cc37f; seed 1, as for every controller.
controller:
  ros__parameters:
    fontsm_derivative:
      mbar: [0.0204042, 0.00754787]
      a: [5.49699, 5.49699]
      lambda: [0.0722762, 0.0722762]
      b: [0.818159, 0.818159]
      k1: [1.46933, 1.46933]
      k2: [21.2032, 21.2032]
      gamma: [0.53404, 0.53404]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
