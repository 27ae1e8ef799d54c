# motor_feedback with 5 periods of delay: the loop of a busy computer, 5 ms from the sample to
# the torque.
name: motor_feedback_slow
description: nominal, motor encoders only with the link angle estimated, TDE on the applied torque, 5 periods of delay
duration: 20.0
dt: 0.001
metrics_window: [10.0, 20.0]
plant: {torque_limit: [20.0, 10.0], actuator: {mode: delay, delay_steps: 5}}
disturbance:
  sinusoids: [{amplitude: [0.3, 0.1], frequency_hz: 0.7}]
reference:
  type: sinusoids
  components: [{amplitude: [0.5, 0.4], frequency_hz: [0.25, 0.4]}]
sensors: {encoder_resolution_deg: 0.009, feedback: motor, estimate_cutoff_hz: 50.0, tde_torque: effort}
