# Gains of the fontsm_integral controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --family train --rate 250 --controller fontsm_integral --budget 60 --seed 1 --out config/gains/250hz/fontsm_integral.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 60 evaluations: objective 0.02114 at the start -> 0.0158;
# worst plant: RMSE [0.0078751, 0.0184085] rad, chattering [1.585, 0.563] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_integral:
      mbar: [0.0308409, 0.00537724]
      a: [4.74168, 4.74168]
      lambda: [0.848678, 0.848678]
      b: [0.489738, 0.489738]
      k1: [5.19526, 5.19526]
      k2: [0.328449, 0.328449]
      gamma: [0.57085, 0.57085]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
