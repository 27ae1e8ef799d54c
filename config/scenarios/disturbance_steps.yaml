name: disturbance_steps
description: nominal with torque steps at 12 s and 16 s and a 2 Hz disturbance
duration: 20.0
dt: 0.001
metrics_window: [10.0, 20.0]
plant: {torque_limit: [20.0, 10.0], actuator: {mode: delay}}
disturbance:
  sinusoids: [{amplitude: [1.0, 0.4], frequency_hz: 2.0}]
  steps:
    - {time: 12.0, value: [2.0, 1.0]}
    - {time: 16.0, value: [-4.0, -2.0]}
reference:
  type: sinusoids
  components: [{amplitude: [0.5, 0.4], frequency_hz: [0.25, 0.4]}]
sensors: {encoder_resolution_deg: 0.009}
