# Gains of the fontsm_integral controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_integral --scenario nominal --scenario slow_loop --scenario payload --rate 250 --budget 150 --seed 1 --out config/gains/250hz/fontsm_integral.yaml
# Tuned on nominal, slow_loop, payload (worst of them) with seed 1 and 150 evaluations: objective 0.7887 at the start -> 0.003566;
# worst scenario: RMSE [0.0018207, 0.0053071] rad, chattering [0.302, 0.096] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_integral:
      mbar: [0.0308409, 0.00537724]
      a: [4.74168, 4.74168]
      lambda: [0.758678, 0.758678]
      b: [0.489738, 0.489738]
      k1: [5.19526, 5.19526]
      k2: [0.328449, 0.328449]
      gamma: [0.57085, 0.57085]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
