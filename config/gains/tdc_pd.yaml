# Gains of the tdc_pd controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller tdc_pd --family train --optimizer cma --budget 60 --seed 2 --out config/gains/tdc_pd.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by cma with seed 2 and 60 evaluations: objective 0.09771 at the start -> 0.009128;
# worst plant: RMSE [0.0029957, 0.0099233] rad, chattering [2.033, 0.483] N m, saturated [0.0, 0.0] s.
# Started from the gains shipped at cc1dda4; the best of 4 seeds.
controller:
  ros__parameters:
    tdc_pd:
      mbar: [0.023083, 0.00533292]
      kp: [160.913, 160.913]
      kd: [35.2886, 35.2886]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
