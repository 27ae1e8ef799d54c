# The cfontsm gains for an arm whose drives measure the motors only (MIT actuators; the
# bridge's feedback: motor estimates the link angle): pass it to the controller as a second
# --params-file (cfontsm demo --feedback motor does). Tuned on our arm for the worse of 3 and 5
# periods from the sample to the torque, the TDE on the torque applied (the controller's
# default tde_torque: effort), the link angle estimated at 50 Hz: on an arm of your own, tune
# on its model the same way (docs/identification.md).
# Made by: cfontsm tune --controller cfontsm --scenario motor_feedback --scenario motor_feedback_slow --budget 150 --seed 1 --out config/motor_feedback.yaml
controller:
  ros__parameters:
    cfontsm:
      mbar: [0.00742583, 0.0138756]
      a1: [0.0630402, 0.0630402]
      lambda1: [0.286836, 0.286836]
      b1: [0.554612, 0.554612]
      a2: [0.170998, 0.170998]
      lambda2: [0.513606, 0.513606]
      b2: [0.705659, 0.705659]
      k1: [33.3906, 33.3906]
      k2: [56.5953, 56.5953]
      gamma: [0.291051, 0.291051]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
