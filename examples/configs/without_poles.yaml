# The embedded default without its poles goal (the default until
# 2026-12-24): every goal on the flight, none on the linearised closed loop.
#
# The front then keeps rows that meet every goal on the 32 s task but are
# unstable as linearised, and grow in a longer flight; sera tune lists them
# (docs/analysis.md has the measured counts). Kept to show what the goal
# removes, not as a setting to fly.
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
