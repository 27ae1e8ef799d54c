# Gains of the tdc_pd controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --family train --rate 250 --controller tdc_pd --budget 60 --seed 1 --out config/gains/250hz/tdc_pd.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 60 evaluations: objective 0.1458 at the start -> 0.02337;
# worst plant: RMSE [0.0098013, 0.0212104] rad, chattering [0.165, 0.039] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    tdc_pd:
      mbar: [0.0287658, 0.0059541]
      kp: [121.483, 121.483]
      kd: [19.1749, 19.1749]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
