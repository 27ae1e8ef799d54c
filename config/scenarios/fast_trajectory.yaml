name: fast_trajectory
description: two-sine reference four times faster (1 / 1.5 Hz), near the cable mode's reach
duration: 20.0
dt: 0.001
metrics_window: [10.0, 20.0]
plant: {torque_limit: [20.0, 10.0], actuator: {mode: delay}}
disturbance:
  sinusoids: [{amplitude: [0.3, 0.1], frequency_hz: 0.7}]
reference:
  type: sinusoids
  components:
    - {amplitude: [0.4, 0.3], frequency_hz: [1.0, 1.5]}
    - {amplitude: [0.1, 0.1], frequency_hz: [0.3, 0.2]}
sensors: {encoder_resolution_deg: 0.009}
