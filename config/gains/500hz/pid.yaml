# Gains of the pid controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller pid --scenario nominal --scenario slow_loop --scenario payload --rate 500 --budget 150 --seed 1 --out config/gains/500hz/pid.yaml
# Tuned on nominal, slow_loop, payload (worst of them) with seed 1 and 150 evaluations: objective 0.2125 at the start -> 0.0108;
# worst scenario: RMSE [0.0100179, 0.0115798] rad, chattering [0.31, 0.075] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    pid:
      kp: [608.765, 126.3]
      ki: [1.08571, 2.02015]
      kd: [5.1342, 1.20852]
      i_clamp: [0.930402, 0.930402]
      torque_limit: [20.0, 10.0]
