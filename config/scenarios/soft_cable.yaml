name: soft_cable
description: nominal with the cable stiffness at 30 % (a slack or worn cable)
duration: 20.0
dt: 0.001
metrics_window: [10.0, 20.0]
plant: {stiffness_scale: 0.3, torque_limit: [20.0, 10.0], actuator: {mode: delay}}
disturbance:
  sinusoids: [{amplitude: [0.3, 0.1], frequency_hz: 0.7}]
reference:
  type: sinusoids
  components: [{amplitude: [0.5, 0.4], frequency_hz: [0.25, 0.4]}]
sensors: {encoder_resolution_deg: 0.009}
