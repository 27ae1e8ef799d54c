# Gains of the tdc_pd controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller tdc_pd --family train --rate 500 --optimizer sobol-nm --budget 150 --seed 2 --gains F --out config/gains/500hz/tdc_pd.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 2 and 150 evaluations: objective 0.1703 at the start -> 0.004798;
# worst plant: RMSE [0.0020147, 0.0043323] rad, chattering [1.19, 0.309] N m, saturated [0.0, 0.0] s.
# Started from F = git show b0aeca5^:config/gains/500hz/tdc_pd.yaml (the band's gains before the family tuning); the best of seeds [1, 2, 3].
controller:
  ros__parameters:
    tdc_pd:
      mbar: [0.0210127, 0.00524663]
      kp: [375.975, 375.975]
      kd: [80.72, 80.72]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
