# Gains of the pid controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller pid --family train --rate 500 --optimizer sobol-nm --budget 150 --seed 2 --gains F --out config/gains/500hz/pid.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 2 and 150 evaluations: objective 0.07303 at the start -> 0.01438;
# worst plant: RMSE [0.0111365, 0.0074873] rad, chattering [0.268, 0.334] N m, saturated [0.0, 0.0] s.
# Started from F = git show b0aeca5^:config/gains/500hz/pid.yaml (the band's gains before the family tuning); the best of seeds [1, 2, 3].
controller:
  ros__parameters:
    pid:
      kp: [620.066, 72.3546]
      ki: [0.176081, 465.895]
      kd: [0.0124088, 1.5108]
      i_clamp: [3.92348, 3.92348]
      torque_limit: [20.0, 10.0]
