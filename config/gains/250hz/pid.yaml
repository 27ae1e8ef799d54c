# Gains of the pid controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller pid --scenario nominal --scenario slow_loop --scenario payload --rate 250 --budget 150 --seed 1 --out config/gains/250hz/pid.yaml
# Tuned on nominal, slow_loop, payload (worst of them) with seed 1 and 150 evaluations: objective 0.5127 at the start -> 0.007445;
# worst scenario: RMSE [0.0065935, 0.0082953] rad, chattering [0.091, 0.009] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    pid:
      kp: [99.9535, 25.0288]
      ki: [56.9902, 132.22]
      kd: [2.98415, 0.0588189]
      i_clamp: [6.80358, 6.80358]
      torque_limit: [20.0, 10.0]
