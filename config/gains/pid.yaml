# Gains of the pid controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller pid --scenario nominal --scenario slow_loop --budget 150 --seed 1 --out config/gains/pid.yaml
# Tuned on nominal, slow_loop (worst of them) with seed 1 and 150 evaluations: objective 0.02468 at the start -> 0.002744;
# worst scenario: RMSE [0.002594, 0.0028841] rad, chattering [0.866, 0.14] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    pid:
      kp: [1185.68, 269.459]
      ki: [28.8891, 0.1]
      kd: [7.16775, 1.06764]
      i_clamp: [0.722231, 0.722231]
      torque_limit: [20.0, 10.0]
