# Gains of the fontsm_integral controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_integral --scenario nominal --scenario slow_loop --scenario payload --rate 500 --budget 150 --seed 1 --out config/gains/500hz/fontsm_integral.yaml
# Tuned on nominal, slow_loop, payload (worst of them) with seed 1 and 150 evaluations: objective 0.6047 at the start -> 0.001008;
# worst scenario: RMSE [0.0004696, 0.0015388] rad, chattering [0.518, 0.17] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_integral:
      mbar: [0.0294046, 0.00833503]
      a: [0.172004, 0.172004]
      lambda: [0.884801, 0.884801]
      b: [0.147032, 0.147032]
      k1: [5.53111, 5.53111]
      k2: [10.5292, 10.5292]
      gamma: [0.817826, 0.817826]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
