name: point_to_point
description: minimum-jerk moves of 0.8 s between four poses, 0.7 s rests
duration: 20.0
dt: 0.001
metrics_window: [0.0, 20.0]
plant: {torque_limit: [20.0, 10.0], actuator: {mode: delay}}
disturbance:
  sinusoids: [{amplitude: [0.3, 0.1], frequency_hz: 0.7}]
reference:
  type: min_jerk
  move_s: 0.8
  dwell_s: 0.7
  waypoints: [[0.0, 0.0], [0.6, -0.5], [-0.3, 0.6], [0.4, 0.3], [0.0, 0.0],
              [0.6, -0.5], [-0.3, 0.6], [0.4, 0.3], [0.0, 0.0], [0.6, -0.5],
              [-0.3, 0.6], [0.4, 0.3], [0.0, 0.0], [0.0, 0.0]]
sensors: {encoder_resolution_deg: 0.009}
