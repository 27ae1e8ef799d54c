# Gains of the pid controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller pid --family train --optimizer sobol-nm --budget 60 --seed 1 --out config/gains/family/pid.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 60 evaluations: objective 0.02582 at the start -> 0.01903;
# worst plant: RMSE [0.010539, 0.0132123] rad, chattering [1.744, 0.102] N m, saturated [0.0, 0.0] s.
# Started from the gains shipped at 85cc37f; seed 1, as for every controller.
controller:
  ros__parameters:
    pid:
      kp: [640.619, 179.191]
      ki: [1770.83, 343.297]
      kd: [5.58157, 0.244725]
      i_clamp: [0.234641, 0.234641]
      torque_limit: [20.0, 10.0]
