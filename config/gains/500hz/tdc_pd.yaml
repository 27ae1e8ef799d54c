# Gains of the tdc_pd controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --family train --rate 500 --controller tdc_pd --budget 60 --seed 1 --out config/gains/500hz/tdc_pd.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 60 evaluations: objective 0.1703 at the start -> 0.006354;
# worst plant: RMSE [0.003638, 0.0049462] rad, chattering [0.876, 0.319] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    tdc_pd:
      mbar: [0.0169558, 0.00612351]
      kp: [279.47, 279.47]
      kd: [58.3167, 58.3167]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
