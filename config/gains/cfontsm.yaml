# Gains of the cfontsm controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller cfontsm --scenario nominal --budget 120 --seed 1 --out config/gains/cfontsm.yaml
# Tuned on scenario 'nominal' with seed 1 and 120 runs: objective 0.05209 at the start gains -> 0.0002125;
# RMSE [6.68e-05, 0.0003069] rad, chattering [4.81, 0.313] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    cfontsm:
      mbar:
      - 0.0920676642017444
      - 0.006828267221617355
      a1:
      - 1.2421131440862396
      - 1.2421131440862396
      lambda1:
      - 0.22604287427595648
      - 0.22604287427595648
      b1:
      - 0.6321098566677669
      - 0.6321098566677669
      a2:
      - 54.99748121802824
      - 54.99748121802824
      lambda2:
      - 0.15423589852886097
      - 0.15423589852886097
      b2:
      - 0.5138694300244104
      - 0.5138694300244104
      k1:
      - 15.462268959993882
      - 15.462268959993882
      k2:
      - 0.40631457166238283
      - 0.40631457166238283
      gamma:
      - 0.24850178725644045
      - 0.24850178725644045
      tde_cutoff_hz:
      - 50.0
      - 50.0
      torque_limit:
      - 20.0
      - 10.0
