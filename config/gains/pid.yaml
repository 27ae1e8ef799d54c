# Gains of the pid controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller pid --family train --optimizer cma --budget 60 --seed 3 --out config/gains/pid.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by cma with seed 3 and 60 evaluations: objective 0.08386 at the start -> 0.02589;
# worst plant: RMSE [0.0122306, 0.0235642] rad, chattering [2.903, 0.398] N m, saturated [0.406, 0.0] s.
# Started from the gains shipped at cc1dda4; the best of 4 seeds.
controller:
  ros__parameters:
    pid:
      kp: [771.914, 127.432]
      ki: [1442.92, 222.217]
      kd: [6.4907, 0.360233]
      i_clamp: [0.144556, 0.144556]
      torque_limit: [20.0, 10.0]
