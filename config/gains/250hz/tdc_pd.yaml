# Gains of the tdc_pd controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller tdc_pd --scenario nominal --scenario slow_loop --scenario payload --rate 250 --budget 150 --seed 1 --out config/gains/250hz/tdc_pd.yaml
# Tuned on nominal, slow_loop, payload (worst of them) with seed 1 and 150 evaluations: objective 0.1515 at the start -> 0.002525;
# worst scenario: RMSE [0.0011553, 0.0038928] rad, chattering [0.161, 0.032] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    tdc_pd:
      mbar: [0.0281822, 0.00551036]
      kp: [322.258, 322.258]
      kd: [38.293, 38.293]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
