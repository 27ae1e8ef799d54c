# Gains of the tdc_pd controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller tdc_pd --scenario nominal --scenario slow_loop --scenario payload --rate 500 --budget 150 --seed 1 --out config/gains/500hz/tdc_pd.yaml
# Tuned on nominal, slow_loop, payload (worst of them) with seed 1 and 150 evaluations: objective 0.06277 at the start -> 0.000793;
# worst scenario: RMSE [0.0005578, 0.0010228] rad, chattering [0.404, 0.129] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    tdc_pd:
      mbar: [0.0269864, 0.00859677]
      kp: [647.713, 647.713]
      kd: [53.2512, 53.2512]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
