# The family the gains are tuned on: 16 plants around the reference arm (nominal scenario), each
# drawn from its seed (1000-1015; the test family's seeds are 2000 on, so the two never share a
# plant). Ranges: what a user's arm may differ from our model by, moderately (see docs/comparison.md).
name: train
description: 16 plants around nominal, moderate ranges, 4 s each, for tuning
base: ../scenarios/nominal.yaml
plants: 16
seed: 1000
duration: 4.0                  # s (the test family has 10 s: tuning runs each plant thousands of times)
metrics_window: [1.0, 4.0]     # s
ranges:                        # uniform; *_scale log-uniform; delay_steps a whole number
  payload: [0.0, 0.6]          # kg at the tip of link 2
  inertia_scale: [0.8, 1.25]   # every mass and inertia, J included
  stiffness_scale: [0.4, 1.2]  # per joint: Ks
  friction_scale: [0.5, 2.0]   # per joint: Fc, Fv
  damping_scale: [0.5, 2.0]    # per joint: Dm, Ds
  delay_steps: [1, 3]          # periods from sample to torque
  lag_s: [0.0, 0.002]          # s, first-order actuator lag after the delay
  noise_std_deg: [0.0, 0.015]  # encoder white noise, degrees RMS (on top of 0.009 degree steps)
  disturbance_scale: [0.5, 2.0]  # times the base's 0.3 / 0.1 N m, 0.7 Hz disturbance
  step_torque: [0.0, 1.5]      # N m on joint 1 (half on joint 2), random sign and time in the window
  speed_scale: [0.7, 1.5]      # reference frequencies times this
