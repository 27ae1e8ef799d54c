# The cfontsm gains for motor encoders only (the bridge's feedback: motor) at 500 Hz, as
# config/motor_feedback.yaml is at 1 kHz: cfontsm demo --feedback motor passes the file of the
# loop's rate band (cfontsm_ros.config.motor_feedback_file). Tuned from the 1 kHz file for the
# worse of 3 and 5 periods (6 and 10 ms) from the sample to the torque, run at 500 Hz.
# Made by: cfontsm tune --controller cfontsm --scenario motor_feedback --scenario motor_feedback_slow --rate 500 --gains config/motor_feedback.yaml --budget 150 --seed 1 --out config/gains/500hz/motor_feedback.yaml
# Tuned on motor_feedback, motor_feedback_slow (worst of them) by sobol-nm with seed 1 and 150 evaluations: objective 0.004411 at the start -> 0.002507;
# worst scenario: RMSE [0.0024312, 0.0025726] rad, chattering [0.496, 0.511] N m, saturated [0.0, 0.0] s.
controller:
  ros__parameters:
    tde_torque: effort    # as tuned: the TDE on the torque applied (sensors.tde_torque)
    cfontsm:
      mbar: [0.0117283, 0.0135666]
      a1: [0.0577139, 0.0577139]
      lambda1: [0.35839, 0.35839]
      b1: [0.569324, 0.569324]
      a2: [0.148004, 0.148004]
      lambda2: [0.547472, 0.547472]
      b2: [0.711064, 0.711064]
      k1: [30.0325, 30.0325]
      k2: [37.0312, 37.0312]
      gamma: [0.309162, 0.309162]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
