# Gains of the tdc_pd controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller tdc_pd --scenario nominal --budget 200 --seed 1 --out config/gains/tdc_pd.yaml
# Tuned on scenario 'nominal' with seed 1 and 200 runs: objective 0.08836 at the start gains -> 9.93e-05;
# RMSE [5.43e-05, 0.000128] rad, chattering [1.253, 0.377] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    tdc_pd:
      mbar: [0.025689, 0.00746236]
      kp: [7296.51, 7296.51]
      kd: [209.169, 209.169]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
