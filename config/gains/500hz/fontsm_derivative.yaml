# Gains of the fontsm_derivative controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --family train --rate 500 --controller fontsm_derivative --budget 60 --seed 1 --out config/gains/500hz/fontsm_derivative.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 60 evaluations: objective 0.006229 at the start -> 0.005763;
# worst plant: RMSE [0.0023495, 0.0058812] rad, chattering [0.705, 0.249] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_derivative:
      mbar: [0.0139269, 0.0050366]
      a: [30.1932, 30.1932]
      lambda: [0.0712971, 0.0712971]
      b: [0.837351, 0.837351]
      k1: [4.22481, 4.22481]
      k2: [0.371006, 0.371006]
      gamma: [0.331682, 0.331682]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
