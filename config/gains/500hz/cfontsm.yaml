# Gains of the cfontsm controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --family train --rate 500 --controller cfontsm --budget 60 --seed 3 --out config/gains/500hz/cfontsm.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 3 and 60 evaluations: objective 0.3683 at the start -> 0.006473;
# worst plant: RMSE [0.0028942, 0.0070918] rad, chattering [2.102, 0.85] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    cfontsm:
      mbar: [0.0237259, 0.00716578]
      a1: [0.587621, 0.587621]
      lambda1: [0.124123, 0.124123]
      b1: [0.822273, 0.822273]
      a2: [5.57525, 5.57525]
      lambda2: [0.876067, 0.876067]
      b2: [0.543079, 0.543079]
      k1: [5.36651, 5.36651]
      k2: [0.358529, 0.358529]
      gamma: [0.640531, 0.640531]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
