# Gains of the pid controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --family train --rate 500 --controller pid --budget 60 --seed 2 --out config/gains/500hz/pid.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 2 and 60 evaluations: objective 0.07303 at the start -> 0.03018;
# worst plant: RMSE [0.0143196, 0.0235565] rad, chattering [0.749, 0.132] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    pid:
      kp: [483.091, 94.24]
      ki: [1.98807, 8.12299]
      kd: [4.59229, 0.783897]
      i_clamp: [1.12669, 1.12669]
      torque_limit: [20.0, 10.0]
