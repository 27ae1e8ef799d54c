# Gains of the pid controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller pid --family train --optimizer sobol-nm --budget 150 --seed 1 --gains F --out config/gains/family/pid.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 150 evaluations: objective 0.08386 at the start -> 0.01816;
# worst plant: RMSE [0.0099431, 0.0123785] rad, chattering [1.493, 0.266] N m, saturated [0.0, 0.0] s.
# Started from F = the 1 kHz default gains (config/gains/pid.yaml); the best of seeds [1, 2, 3].
controller:
  ros__parameters:
    pid:
      kp: [688.698, 208.82]
      ki: [6.23676, 0.206308]
      kd: [4.71413, 0.799615]
      i_clamp: [1.32529, 1.32529]
      torque_limit: [20.0, 10.0]
