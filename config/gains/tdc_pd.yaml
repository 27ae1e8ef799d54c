# Gains of the tdc_pd controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller tdc_pd --scenario nominal --scenario slow_loop --budget 150 --seed 1 --out config/gains/tdc_pd.yaml
# Tuned on nominal, slow_loop (worst of them) with seed 1 and 150 evaluations: objective 0.1465 at the start -> 0.000167;
# worst scenario: RMSE [9.36e-05, 0.0002265] rad, chattering [1.084, 0.316] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    tdc_pd:
      mbar: [0.0266532, 0.00738276]
      kp: [3655.55, 3655.55]
      kd: [127.25, 127.25]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
