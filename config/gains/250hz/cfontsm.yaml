# Gains of the cfontsm controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --family train --rate 250 --controller cfontsm --budget 60 --seed 2 --out config/gains/250hz/cfontsm.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 2 and 60 evaluations: objective 0.07178 at the start -> 0.01578;
# worst plant: RMSE [0.0077885, 0.016809] rad, chattering [0.166, 0.043] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    cfontsm:
      mbar: [0.026779, 0.00542595]
      a1: [0.0688396, 0.0688396]
      lambda1: [0.472455, 0.472455]
      b1: [0.846687, 0.846687]
      a2: [3.82804, 3.82804]
      lambda2: [0.81286, 0.81286]
      b2: [0.756206, 0.756206]
      k1: [25.2061, 25.2061]
      k2: [0.183975, 0.183975]
      gamma: [0.586977, 0.586977]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
