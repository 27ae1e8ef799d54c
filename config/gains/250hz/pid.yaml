# Gains of the pid controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --family train --rate 250 --controller pid --budget 60 --seed 1 --out config/gains/250hz/pid.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 60 evaluations: objective 0.1306 at the start -> 0.0262;
# worst plant: RMSE [0.0178192, 0.0179547] rad, chattering [0.44, 0.019] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    pid:
      kp: [59.0669, 39.5731]
      ki: [120.433, 91.1275]
      kd: [5.59755, 0.0535443]
      i_clamp: [8.23977, 8.23977]
      torque_limit: [20.0, 10.0]
