# Gains of the fontsm_derivative controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_derivative --family train --optimizer cma --budget 60 --seed 1 --out config/gains/fontsm_derivative.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by cma with seed 1 and 60 evaluations: objective 0.2255 at the start -> 0.00603;
# worst plant: RMSE [0.0033211, 0.0044774] rad, chattering [1.44, 0.801] N m, saturated [0.0, 0.0] s.
# Started from the gains shipped at cc1dda4; the best of 4 seeds.
controller:
  ros__parameters:
    fontsm_derivative:
      mbar: [0.0161973, 0.00871648]
      a: [5.21488, 5.21488]
      lambda: [0.0511119, 0.0511119]
      b: [0.847364, 0.847364]
      k1: [1.05231, 1.05231]
      k2: [11.6869, 11.6869]
      gamma: [0.556668, 0.556668]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
