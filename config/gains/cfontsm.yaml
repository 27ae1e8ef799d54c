# Gains of the cfontsm controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller cfontsm --scenario nominal --budget 200 --seed 1 --out config/gains/cfontsm.yaml
# Tuned on scenario 'nominal' with seed 1 and 200 runs: objective 0.05209 at the start gains -> 8.564e-05;
# RMSE [6.03e-05, 9.58e-05] rad, chattering [1.01, 0.502] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    cfontsm:
      mbar: [0.0173457, 0.00817218]
      a1: [1.43321, 1.43321]
      lambda1: [0.232905, 0.232905]
      b1: [0.802261, 0.802261]
      a2: [0.567044, 0.567044]
      lambda2: [0.778072, 0.778072]
      b2: [0.513438, 0.513438]
      k1: [242.009, 242.009]
      k2: [2.43392, 2.43392]
      gamma: [0.859273, 0.859273]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
