# Gains of the pid controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller pid --scenario nominal --budget 200 --seed 1 --out config/gains/pid.yaml
# Tuned on scenario 'nominal' with seed 1 and 200 runs: objective 0.02467 at the start gains -> 0.0004327;
# RMSE [0.0001437, 0.0007088] rad, chattering [0.878, 0.407] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    pid:
      kp: [877.403, 1066.54]
      ki: [10000.0, 3.47705]
      kd: [7.66973, 3.01101]
      i_clamp: [10.8643, 10.8643]
      torque_limit: [20.0, 10.0]
