# Gains of the pid controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller pid --scenario nominal --budget 200 --seed 1 --out config/gains/pid.yaml
# Tuned on scenario 'nominal' with seed 1 and 200 runs: objective 0.02467 at the start gains -> 0.0005685;
# RMSE [0.0004207, 0.0007131] rad, chattering [0.076, 0.228] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    pid:
      kp: [1189.98, 201.915]
      ki: [730.914, 1424.17]
      kd: [0.0110028, 1.956]
      i_clamp: [20.0, 20.0]
      torque_limit: [20.0, 10.0]
