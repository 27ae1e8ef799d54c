# Gains of the cfontsm controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller cfontsm --family train --optimizer sobol-nm --budget 60 --seed 1 --out config/gains/family/cfontsm.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 60 evaluations: objective 0.005342 at the start -> 0.003495;
# worst plant: RMSE [0.0028178, 0.0028062] rad, chattering [1.108, 0.508] N m, saturated [0.0, 0.0] s.
# Started from the gains shipped at 85cc37f; seed 1, as for every controller.
controller:
  ros__parameters:
    cfontsm:
      mbar: [0.0123597, 0.00500744]
      a1: [0.136534, 0.136534]
      lambda1: [0.838484, 0.838484]
      b1: [0.647308, 0.647308]
      a2: [3.06871, 3.06871]
      lambda2: [0.889581, 0.889581]
      b2: [0.664497, 0.664497]
      k1: [48.1454, 48.1454]
      k2: [2.58942, 2.58942]
      gamma: [0.731037, 0.731037]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
