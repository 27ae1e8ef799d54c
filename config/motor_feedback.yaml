# The cfontsm gains for an arm whose drives measure the motors only (MIT actuators; the
# bridge's feedback: motor estimates the link angle): pass it to the controller as a second
# --params-file (cfontsm demo --feedback motor does). Tuned on our arm for the worse of 3 and 5
# periods from the sample to the torque, the TDE on the torque applied (tde_torque:
# effort, set below), the link angle estimated at 50 Hz: on an arm of your own, tune
# on its model the same way (docs/identification.md).
# Made by: cfontsm tune --controller cfontsm --scenario motor_feedback --scenario motor_feedback_slow --budget 150 --seed 1 --out config/motor_feedback.yaml
# Tuned on motor_feedback, motor_feedback_slow (worst of them) with seed 1 and 150 evaluations: objective 0.009258 at the start -> 0.002328;
# worst scenario: RMSE [0.0030509, 0.0015905] rad, chattering [0.526, 0.901] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    tde_torque: effort    # as tuned: the TDE on the torque applied (sensors.tde_torque)
    cfontsm:
      mbar: [0.00675078, 0.0131702]
      a1: [0.0622162, 0.0622162]
      lambda1: [0.267748, 0.267748]
      b1: [0.549388, 0.549388]
      a2: [0.200112, 0.200112]
      lambda2: [0.552601, 0.552601]
      b2: [0.745972, 0.745972]
      k1: [32.6262, 32.6262]
      k2: [66.53, 66.53]
      gamma: [0.261979, 0.261979]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
