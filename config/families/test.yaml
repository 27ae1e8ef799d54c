# The family the controllers are judged on: 32 plants (seeds 2000-2031, none in the train
# family), with wider ranges than the train family's, so part of it is out of the tuning's
# distribution on purpose (see docs/comparison.md).
name: test
description: 32 plants around nominal, wider ranges than train, 10 s each, for judging
base: ../scenarios/nominal.yaml
plants: 32
seed: 2000
duration: 10.0                 # s
metrics_window: [2.0, 10.0]    # s
ranges:                        # uniform; *_scale log-uniform; delay_steps a whole number
  payload: [0.0, 0.9]          # kg at the tip of link 2
  inertia_scale: [0.7, 1.4]    # every mass and inertia, J included
  stiffness_scale: [0.3, 1.3]  # per joint: Ks
  friction_scale: [0.4, 2.5]   # per joint: Fc, Fv
  damping_scale: [0.4, 2.5]    # per joint: Dm, Ds
  delay_steps: [1, 4]          # periods from sample to torque
  lag_s: [0.0, 0.003]          # s, first-order actuator lag after the delay
  noise_std_deg: [0.0, 0.025]  # encoder white noise, degrees RMS (on top of 0.009 degree steps)
  disturbance_scale: [0.5, 2.5]  # times the base's 0.3 / 0.1 N m, 0.7 Hz disturbance
  step_torque: [0.0, 2.5]      # N m on joint 1 (half on joint 2), random sign and time in the window
  speed_scale: [0.6, 1.8]      # reference frequencies times this
