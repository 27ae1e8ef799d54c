# Gains of the tdc_pd controller (ROS 2 parameter file; --params-file).
# Made by: cfontsm tune --controller tdc_pd --family train --optimizer sobol-nm --budget 60 --seed 1 --out config/gains/family/tdc_pd.yaml
# Tuned on family train (16 plants, mean + worst 20 %) by sobol-nm with seed 1 and 60 evaluations: objective 0.009127 at the start -> 0.003699;
# worst plant: RMSE [0.0017212, 0.0032014] rad, chattering [1.748, 0.678] N m, saturated [0.0, 0.0] s.
# Started from the gains shipped at 85cc37f; seed 1, as for every controller.
controller:
  ros__parameters:
    tdc_pd:
      mbar: [0.0191397, 0.00725239]
      kp: [413.126, 413.126]
      kd: [53.2545, 53.2545]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
