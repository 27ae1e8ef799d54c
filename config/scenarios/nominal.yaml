# Reference arm as in config/ (our values), a two-sine reference, a small lumped disturbance.
name: nominal
description: reference arm, 0.25/0.4 Hz sines, small sinusoidal disturbance
duration: 20.0          # s
dt: 0.001               # control period, s
metrics_window: [10.0, 20.0]
plant:
  payload: 0.0          # kg at the tip of link 2
  stiffness_scale: 1.0  # times Ks
  friction_scale: 1.0   # times Fc and Fv
  inertia_scale: 1.0    # times link masses, link inertias and J
  torque_limit: [20.0, 10.0]   # N m, actuator and every controller
  actuator: {mode: delay}      # none | delay (delay_steps periods, default 1, as in the ROS loop) | lag (lag_s)
disturbance:
  sinusoids:
    - {amplitude: [0.3, 0.1], frequency_hz: 0.7, phase: 0.0}   # N m
  steps: []
reference:
  type: sinusoids
  offset: [0.0, 0.0]
  components:
    - {amplitude: [0.5, 0.4], frequency_hz: [0.25, 0.4], phase: [0.0, 0.0]}
sensors:
  encoder_resolution_deg: 0.009
  noise_std_deg: 0.0
  seed: 0
initial:
  q: [0.0, 0.0]         # rad, at rest, cable at its gravity equilibrium
