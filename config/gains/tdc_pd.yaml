# Gains of the tdc_pd controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller tdc_pd --scenario nominal --budget 200 --seed 1 --out config/gains/tdc_pd.yaml
# Tuned on scenario 'nominal' with seed 1 and 200 runs: objective 0.03524 at the start gains -> 7.411e-05;
# RMSE [4.96e-05, 8.23e-05] rad, chattering [1.163, 0.475] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    tdc_pd:
      mbar: [0.0228659, 0.00886635]
      kp: [9909.81, 9909.81]
      kd: [232.405, 232.405]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
