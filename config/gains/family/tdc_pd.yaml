# Gains of the tdc_pd controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller tdc_pd --family train --optimizer sobol-nm --budget 150 --seed 2 --gains F --out config/gains/family/tdc_pd.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 2 and 150 evaluations: objective 0.09771 at the start -> 0.002786;
# worst plant: RMSE [0.0014959, 0.0022883] rad, chattering [2.136, 0.722] N m, saturated [0.0, 0.0] s.
# Started from F = the 1 kHz default gains (config/gains/tdc_pd.yaml); the best of seeds [1, 2, 3].
controller:
  ros__parameters:
    tdc_pd:
      mbar: [0.0148537, 0.00501216]
      kp: [719.139, 719.139]
      kd: [123.338, 123.338]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
