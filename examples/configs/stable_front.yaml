# The embedded default with one more hard goal: the linearised closed loop
# stable at hover and along the path (sera analyze's spectral radius below
# 0.999999: any slow mode decays, within 5.5 h at the slowest).
#
# Without it, 9 of the default front's 60 rows (row A among them) are
# unstable as linearised. They meet every goal on the 32 s task, but grow
# in a longer flight: row 8 diverged at 126 s in a 150 s flight. With it,
# every row is stable, and the knee tracks at 3.36 against the default's 3.74
# (smoothness 0.036 against 0.029). sera tune prints each reported row's
# stability either way (docs/analysis.md).
# tuning.goals replaces the default goals, so they are all listed.
tuning:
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
    - {type: poles, hard: true, max_spectral_radius: 0.999999}
