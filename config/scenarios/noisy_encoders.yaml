name: noisy_encoders
description: nominal with 0.02 degree RMS white noise on both encoders
duration: 20.0
dt: 0.001
metrics_window: [10.0, 20.0]
plant: {torque_limit: [20.0, 10.0], actuator: {mode: delay}}
disturbance:
  sinusoids: [{amplitude: [0.3, 0.1], frequency_hz: 0.7}]
reference:
  type: sinusoids
  components: [{amplitude: [0.5, 0.4], frequency_hz: [0.25, 0.4]}]
sensors: {encoder_resolution_deg: 0.009, noise_std_deg: 0.02, seed: 7}
