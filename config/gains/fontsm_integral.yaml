# Gains of the fontsm_integral controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_integral --family train --optimizer cma --budget 60 --seed 4 --out config/gains/fontsm_integral.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by cma with seed 4 and 60 evaluations: objective 0.681 at the start -> 0.004181;
# worst plant: RMSE [0.003903, 0.0024366] rad, chattering [1.206, 0.791] N m, saturated [0.0, 0.0] s.
# Started from the gains shipped at cc1dda4; the best of 4 seeds.
controller:
  ros__parameters:
    fontsm_integral:
      mbar: [0.00827839, 0.00537974]
      a: [1.23629, 1.23629]
      lambda: [0.717226, 0.717226]
      b: [0.573324, 0.573324]
      k1: [8.53958, 8.53958]
      k2: [90.8159, 90.8159]
      gamma: [0.75716, 0.75716]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
