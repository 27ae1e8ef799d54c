# Gains of the fontsm_derivative controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_derivative --family train --rate 500 --optimizer sobol-nm --budget 150 --seed 1 --gains F --out config/gains/500hz/fontsm_derivative.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 150 evaluations: objective 0.006229 at the start -> 0.005045;
# worst plant: RMSE [0.002164, 0.0045751] rad, chattering [1.015, 0.32] N m, saturated [0.0, 0.0] s.
# Started from F = git show b0aeca5^:config/gains/500hz/fontsm_derivative.yaml (the band's gains before the family tuning); the best of seeds [1, 2, 3].
controller:
  ros__parameters:
    fontsm_derivative:
      mbar: [0.0161791, 0.00510579]
      a: [24.8908, 24.8908]
      lambda: [0.0783469, 0.0783469]
      b: [0.833786, 0.833786]
      k1: [4.90475, 4.90475]
      k2: [1.13868, 1.13868]
      gamma: [0.199602, 0.199602]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
