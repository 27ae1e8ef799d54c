# Gains of the fontsm_integral controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --family train --rate 500 --controller fontsm_integral --budget 60 --seed 1 --out config/gains/500hz/fontsm_integral.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 60 evaluations: objective 0.4503 at the start -> 0.01032;
# worst plant: RMSE [0.0044134, 0.0123585] rad, chattering [0.389, 0.083] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_integral:
      mbar: [0.027301, 0.00585557]
      a: [2.52748, 2.52748]
      lambda: [0.803807, 0.803807]
      b: [0.445815, 0.445815]
      k1: [12.0653, 12.0653]
      k2: [0.387171, 0.387171]
      gamma: [0.617865, 0.617865]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
