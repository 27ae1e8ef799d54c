# Gains of the fontsm_integral controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_integral --family train --rate 500 --optimizer sobol-nm --budget 150 --seed 3 --gains F --out config/gains/500hz/fontsm_integral.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 3 and 150 evaluations: objective 0.4503 at the start -> 0.003743;
# worst plant: RMSE [0.0019917, 0.0029577] rad, chattering [0.348, 0.097] N m, saturated [0.0, 0.0] s.
# Started from F = git show b0aeca5^:config/gains/500hz/fontsm_integral.yaml (the band's gains before the family tuning); the best of seeds [1, 2, 3].
controller:
  ros__parameters:
    fontsm_integral:
      mbar: [0.0182824, 0.00532749]
      a: [1.87417, 1.87417]
      lambda: [0.484182, 0.484182]
      b: [0.50954, 0.50954]
      k1: [26.7611, 26.7611]
      k2: [26.3095, 26.3095]
      gamma: [0.477604, 0.477604]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
