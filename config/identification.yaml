# The controller of the identification experiment (cfontsm identify --excite): classic TDC
# with soft gains (a natural frequency of 20 rad/s, critically damped, a small Mbar and N_hat
# low-passed at 20 Hz, so that encoder steps do not become torque noise that rings the cables),
# so an arm whose model is not known yet follows the excitation safely and smoothly; tracking
# accuracy does not matter for the fit, which uses what was measured. cfontsm identify passes this file to the
# controller after controller.yaml, then sets the reference file, the trajectory and velocity
# limits and the torque limit from its own options.
controller:
  ros__parameters:
    controller_type: tdc_pd
    tracking_error_limit: 0.15   # rad
    reference:
      ramp_s: 3.0                # s, from the pose at enable onto the excitation
    tdc_pd:
      mbar: [0.015, 0.004]       # kg m^2, well inside 0 < Mbar < 2 (M + J) of arms like ours
      kp: [400.0, 400.0]         # 1/s^2
      kd: [40.0, 40.0]           # 1/s
      tde_cutoff_hz: [20.0, 20.0]
