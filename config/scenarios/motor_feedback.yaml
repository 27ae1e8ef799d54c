# Only the motors' encoders measure (MIT actuators): the link angle is estimated from the motor
# angle and the motor-side torque balance (the bridge's feedback: motor), the TDE takes the
# torque the drives report, and the torque acts 3 periods after the sample, as through the
# emulated CAN stack (the drives' sample to the command about 2-2.5 ms, then the bridge's next
# cycle).
name: motor_feedback
description: nominal, motor encoders only with the link angle estimated, TDE on the applied torque, 3 periods of delay
duration: 20.0
dt: 0.001
metrics_window: [10.0, 20.0]
plant: {torque_limit: [20.0, 10.0], actuator: {mode: delay, delay_steps: 3}}
disturbance:
  sinusoids: [{amplitude: [0.3, 0.1], frequency_hz: 0.7}]
reference:
  type: sinusoids
  components: [{amplitude: [0.5, 0.4], frequency_hz: [0.25, 0.4]}]
sensors: {encoder_resolution_deg: 0.009, feedback: motor, estimate_cutoff_hz: 50.0, tde_torque: effort}
