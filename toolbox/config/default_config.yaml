# sera's embedded default: a physically consistent aerial manipulator flying
# the seed's §5.5 task. `sera tune`, `sera simulate`, `sera compare` and
# Python's sera.tune() start from this when no --config is given; a --config
# file overrides any key of it. The seed's idealised Table 5.1 case is
# examples/configs/seed_case.yaml.
#
# Why not Table 5.1: its 1.24 kg m^2 body on a 0.1 m rotor arm needs rotor
# forces of -18.5 ... +33.5 N to fly set 4 (hover is 5.6 N per rotor), and
# its task starts with a 2.2 m step; no rotor pushes backwards.
plant:
  body:
    # PX4's x500 simulation model (PX4-Autopilot, Tools/simulation/gz/models/
    # x500_base and x500): m = 2.0 kg (the seed's m_b), I = diag(0.021667,
    # 0.021667, 0.04) kg m^2, rotors at (+-0.174, +-0.174) m, i.e. 0.246 m
    # from the centre, motor constant 8.54858e-6 N/(rad/s)^2, moment constant
    # 0.016 m, maximum rotor speed 1000 rad/s. sera's mixing (5.18) is the
    # seed's "+" layout with l = 0.246 m: it gives less roll and pitch
    # authority than the x500's "x" (conservative).
    mass_kg: 2.0
    inertia_diag_kgm2: [0.021667, 0.021667, 0.04]
    rotor_arm_length_m: 0.246
    thrust_factor: 8.54858e-6
    drag_factor: 1.36777e-7   # 0.016 m x 8.54858e-6
  # The seed's arm geometry (three 0.1 m, 0.1 kg links), with inertias a
  # rigid body can have: solid rods of radius 1 cm about their centre,
  # I_x = m r^2 / 2, I_y = I_z = m (3 r^2 + L^2) / 12. (Table 5.1's own link
  # inertia [0.0025, 0.0025, 0.0075] breaks the triangle inequality.)
  links:
    - {length_m: 0.1, mass_kg: 0.1, inertia_diag_kgm2: [5.0e-6, 8.5833e-5, 8.5833e-5]}
    - {length_m: 0.1, mass_kg: 0.1, inertia_diag_kgm2: [5.0e-6, 8.5833e-5, 8.5833e-5]}
    - {length_m: 0.1, mass_kg: 0.1, inertia_diag_kgm2: [5.0e-6, 8.5833e-5, 8.5833e-5]}
  # Rotors push only, up to the x500's 8.54858e-6 x 1000^2 = 8.55 N each:
  # thrust-to-weight 1.52 with the arm, 1.39 with a 0.2 kg payload.
  rotor_force_limits: {enabled: true, min_n: 0.0, max_n: 8.54858}
controller:
  # Roll and pitch first, then thrust, yaw last (PX4's mixer), with
  # conditional integration while the allocation saturates.
  allocation: priority
  # Holding altitude at tilt theta takes m g / cos(theta); with the 0.2 kg
  # payload and 20 % of the total thrust kept for attitude control,
  # cos(theta) >= 2.5 x 9.81 / (0.8 x 4 x 8.55) gives theta <= 26.4 deg.
  tilt_limit_deg: 25
  # The approach's and the circle's accelerations fed forward, as PX4 feeds
  # its trajectory setpoints' accelerations: without it the loop lags the
  # approach by up to 0.14 m with these gains, with it by 0.004 m.
  reference_acceleration_feedforward: true
  # Hand-tuned for this airframe, inside Table 5.2's [0, 50] bounds: the
  # computed-torque loops place their poles independently of the inertias;
  # attitude (omega_n = 6 rad/s, zeta = 1) about three times faster than
  # position (omega_n = 1.4, zeta = 0.9), joints omega_n = 4, zeta = 1.
  gains:
    kp_x: 2.0
    ki_x: 0.0
    kd_x: 2.5
    kp_y: 2.0
    ki_y: 0.0
    kd_y: 2.5
    kp_z: 4.0
    ki_z: 0.5
    kd_z: 4.0
    kp_phi: 36.0
    ki_phi: 0.0
    kd_phi: 12.0
    kp_theta: 36.0
    ki_theta: 0.0
    kd_theta: 12.0
    kp_psi: 16.0
    ki_psi: 0.0
    kd_psi: 8.0
    kp_eta1: 16.0
    ki_eta1: 0.0
    kd_eta1: 8.0
    kp_eta2: 16.0
    ki_eta2: 0.0
    kd_eta2: 8.0
    kp_eta3: 16.0
    ki_eta3: 0.0
    kd_eta3: 8.0
scenario:
  reference:
    # The §5.5 circle starts 2.24 m from the initial hover at (0, 0, 3) m: a
    # 5 s minimum-jerk approach joins it (peak 0.84 m/s, 0.52 m/s^2). A
    # flight shorter than 5 s that does not set approach_s approaches over
    # its whole duration.
    approach_s: 5
# The MPC comparator of `sera compare` (docs/mpc.md: formulation, ranges).
mpc:
  prediction_horizon: 10   # N samples of 0.02 s, 1..200
  control_horizon: 10      # M, 1..N; inputs after M repeat the last
  # Bryson's rule, 1 / acceptable deviation^2, SI units: 5 cm of position,
  # 0.52 rad (30 deg) of roll and pitch (free to serve the position), 3 deg
  # of yaw, 2 deg of joint angle, 0.5 m/s, 1 rad/s of the rates; an input
  # change per sample of 0.5 N per rotor, 0.05 N m per joint. State weights
  # >= 0, input-change weights > 0.
  weights:
    position: 400
    tilt: 3.7
    yaw: 370
    joint: 816
    velocity: 4
    rate: 1
    rotor_force_change: 4
    joint_torque_change: 400
  terminal_cost: true      # the LQR cost-to-go of the linearisation on the last state
  joint_torque_limit_nm: 10
  # A constant disturbance on every generalised acceleration, estimated from
  # the one-step prediction error with this time constant: an unknown
  # payload leaves no steady error.
  offset_free: true
  disturbance_time_constant_s: 0.2
  # 0: linearise every sample (the exact LTV MPC); > 0: only when an angle
  # (roll, pitch, yaw, a joint) has moved more than this since the last
  # linearisation. At 2 the default task flies the same objectives to 1e-4
  # at about a tenth of the cost (docs/mpc.md): set it for mpc.tune.
  relinearise_deg: 0
  max_solve_ms: 0          # cap on one QP's wall time; 0: none
  qp_max_iterations: 50
  tune: false              # true: sera compare tunes the weights with NSGA-II within --budget
  tune_decades: 2          # each tuned weight within 10^(+-2) of the value above
