# Gains of the cfontsm controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller cfontsm --family train --rate 500 --optimizer sobol-nm --budget 150 --seed 2 --gains F --out config/gains/500hz/cfontsm.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 2 and 150 evaluations: objective 0.3683 at the start -> 0.004353;
# worst plant: RMSE [0.0022322, 0.0033457] rad, chattering [0.336, 0.11] N m, saturated [0.0, 0.0] s.
# Started from F = git show b0aeca5^:config/gains/500hz/cfontsm.yaml (the band's gains before the family tuning); the best of seeds [1, 2, 3].
controller:
  ros__parameters:
    cfontsm:
      mbar: [0.0186521, 0.0060453]
      a1: [0.311149, 0.311149]
      lambda1: [0.518096, 0.518096]
      b1: [0.739863, 0.739863]
      a2: [4.98981, 4.98981]
      lambda2: [0.321567, 0.321567]
      b2: [0.606289, 0.606289]
      k1: [32.176, 32.176]
      k2: [4.22435, 4.22435]
      gamma: [0.0810671, 0.0810671]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
