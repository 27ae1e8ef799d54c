# Gains of the fontsm_derivative controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_derivative --family train --optimizer sobol-nm --budget 150 --seed 1 --gains F --out config/gains/family/fontsm_derivative.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 150 evaluations: objective 0.2255 at the start -> 0.003748;
# worst plant: RMSE [0.0020699, 0.0027871] rad, chattering [1.199, 0.682] N m, saturated [0.0, 0.0] s.
# Started from F = the 1 kHz default gains (config/gains/fontsm_derivative.yaml); the best of seeds [1, 2, 3].
controller:
  ros__parameters:
    fontsm_derivative:
      mbar: [0.010041, 0.00553776]
      a: [48.5691, 48.5691]
      lambda: [0.0796274, 0.0796274]
      b: [0.907756, 0.907756]
      k1: [6.64075, 6.64075]
      k2: [0.339562, 0.339562]
      gamma: [0.497013, 0.497013]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
