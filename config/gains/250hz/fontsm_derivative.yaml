# Gains of the fontsm_derivative controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --family train --rate 250 --controller fontsm_derivative --budget 60 --seed 1 --out config/gains/250hz/fontsm_derivative.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 60 evaluations: objective 0.03344 at the start -> 0.01778;
# worst plant: RMSE [0.0057366, 0.0214492] rad, chattering [0.38, 0.089] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_derivative:
      mbar: [0.0229143, 0.0054527]
      a: [0.821738, 0.821738]
      lambda: [0.148579, 0.148579]
      b: [0.596162, 0.596162]
      k1: [2.38675, 2.38675]
      k2: [16.3605, 16.3605]
      gamma: [0.625999, 0.625999]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
