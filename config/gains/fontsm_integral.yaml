# Gains of the fontsm_integral controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller fontsm_integral --scenario nominal --budget 120 --seed 1 --out config/gains/fontsm_integral.yaml
# Tuned on scenario 'nominal' with seed 1 and 120 runs: objective 0.03352 at the start gains -> 9.325e-05;
# RMSE [6.25e-05, 0.000109] rad, chattering [0.994, 0.509] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    fontsm_integral:
      mbar:
      - 0.014875003428413127
      - 0.007376388587324625
      a:
      - 0.2886850260230175
      - 0.2886850260230175
      lambda:
      - 0.6274510430919857
      - 0.6274510430919857
      b:
      - 0.3342363763926333
      - 0.3342363763926333
      k1:
      - 49.834816898918106
      - 49.834816898918106
      k2:
      - 300.0
      - 300.0
      gamma:
      - 0.95
      - 0.95
      tde_cutoff_hz:
      - 50.0
      - 50.0
      torque_limit:
      - 20.0
      - 10.0
