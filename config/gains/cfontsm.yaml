# Gains of the cfontsm controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller cfontsm --family train --optimizer cma --budget 60 --seed 1 --out config/gains/cfontsm.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by cma with seed 1 and 60 evaluations: objective 0.0744 at the start -> 0.005458;
# worst plant: RMSE [0.0030868, 0.0034169] rad, chattering [9.091, 2.792] N m, saturated [0.02, 0.0] s.
# Started from the gains shipped at cc1dda4; the best of 4 seeds.
controller:
  ros__parameters:
    cfontsm:
      mbar: [0.0143208, 0.00501623]
      a1: [0.159667, 0.159667]
      lambda1: [0.896074, 0.896074]
      b1: [0.696082, 0.696082]
      a2: [1.88681, 1.88681]
      lambda2: [0.899243, 0.899243]
      b2: [0.671318, 0.671318]
      k1: [36.301, 36.301]
      k2: [1.67954, 1.67954]
      gamma: [0.717559, 0.717559]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
