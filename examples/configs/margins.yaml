# The embedded default tuned for margins as well: every loop, broken in turn
# at its actuator input (f_z, mu, tau) and at the tilt commands (phi_d,
# theta_d), keeps a disk-based gain margin of 6 dB and phase margin of 40 deg
# at hover and along the path (sera analyze shows them; docs/analysis.md).
# tuning.goals replaces the default goals, so they are all listed: the
# default's (tuning::DefaultGoals) but its poles goal, then the margins goal,
# which fails an unstable loop as the poles goal would (it scores 10 rho).
#
# The joints need more than Table 5.2's [0, 50]: under computed torque a
# joint's stiffness is kp times its (small) inertia, while the nominal
# model's gravity torque holds the link. With the default's kp = 16 the
# elbow (tau_2) and wrist (tau_3) tip over statically when their motors give
# 11 % or 4.6 % more torque than modelled (gain margins 0.92 and 0.39 dB at
# 0 rad/s, sera analyze); kp about 400 gives them 6 dB.
tuning:
  gain_upper_bound: {kp_eta1: 500, kd_eta1: 100, kp_eta2: 500, kd_eta2: 100, kp_eta3: 500, kd_eta3: 100}
  goals:
    - {type: tracking, hard: false}
    - {type: smoothness, hard: false}
    - {type: smoothness, hard: true, max: 100}
    - {type: max_position_deviation, hard: true, max_m: 0.1}
    - {type: tracking_start, hard: true, max_s: 10}
    - {type: overshoot, hard: true, max_deg: 10}
    - {type: settling_time, hard: true, max_s: 10}
    - {type: max_tilt, hard: true, max_deg: 45}
    - {type: saturation_time, hard: true, max_share: 0.02}
    - {type: min_altitude, hard: true, min_m: 0.3}
    - {type: rotor_forces, hard: true, min_n: 0, max_n: 8.54858}
    - {type: margins, hard: true, gain_db: 6, phase_deg: 40}
