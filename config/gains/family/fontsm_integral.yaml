# Gains of the fontsm_integral controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_integral --family train --optimizer sobol-nm --budget 60 --seed 1 --out config/gains/family/fontsm_integral.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 60 evaluations: objective 0.00422 at the start -> 0.002221;
# worst plant: RMSE [0.0012745, 0.0015049] rad, chattering [3.07, 1.18] N m, saturated [0.0, 0.0] s.
# Started from the gains shipped at 85cc37f; seed 1, as for every controller.
controller:
  ros__parameters:
    fontsm_integral:
      mbar: [0.0126354, 0.005]
      a: [1.08782, 1.08782]
      lambda: [0.735667, 0.735667]
      b: [0.586431, 0.586431]
      k1: [9.57738, 9.57738]
      k2: [97.6571, 97.6571]
      gamma: [0.727553, 0.727553]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
