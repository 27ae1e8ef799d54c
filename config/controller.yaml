# Parameters of the cfontsm_ros controller, in ROS 2 parameter-file form.
# Gains are per joint (one value per entry of `joints`; a single value applies to all).
# Units: mbar kg m^2, torque_limit N m, tde_cutoff_hz Hz; see README "Controllers".
# These defaults were hand-tuned on the rigid reference arm (offline, `cfontsm simulate`)
# with a 0.009 degree encoder; they are a safe starting point, not an optimum.
controller:
  ros__parameters:
    controller_type: cfontsm
    joints: [joint1, joint2]
    rate_hz: 1000.0
    cfontsm:
      mbar: [0.06, 0.015]
      a1: [1.0, 1.0]
      lambda1: [0.2, 0.2]
      b1: [0.7, 0.7]
      a2: [20.0, 20.0]
      lambda2: [0.7, 0.7]
      b2: [0.7, 0.7]
      k1: [20.0, 20.0]
      k2: [10.0, 10.0]
      gamma: [0.5, 0.5]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
    fontsm_integral:
      mbar: [0.06, 0.015]
      a: [20.0, 20.0]
      lambda: [0.7, 0.7]
      b: [0.6, 0.6]
      k1: [20.0, 20.0]
      k2: [10.0, 10.0]
      gamma: [0.5, 0.5]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
    fontsm_derivative:
      mbar: [0.06, 0.015]
      a: [5.0, 5.0]
      lambda: [0.2, 0.2]
      b: [0.9, 0.9]
      k1: [20.0, 20.0]
      k2: [10.0, 10.0]
      gamma: [0.5, 0.5]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
    tdc_pd:
      mbar: [0.06, 0.015]
      kp: [400.0, 400.0]
      kd: [40.0, 40.0]
      tde_cutoff_hz: [50.0, 50.0]
      torque_limit: [20.0, 10.0]
    pid:
      kp: [150.0, 40.0]
      ki: [300.0, 80.0]
      kd: [6.0, 1.5]
      i_clamp: [10.0, 5.0]
      torque_limit: [20.0, 10.0]
