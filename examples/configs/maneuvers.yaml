# Tuning over several maneuvers at once (issue 21, item 3): every candidate
# flies each tuning.scenarios entry on the embedded default airframe (PX4
# x500 body, rotor limits on), and each goal takes its worst value over them.
# Each entry is a `scenario:` block applied over the base scenario below (the
# default: the seed's §5.5 circle with its 5 s approach), with a name.
#
#   sera tune --config examples/configs/maneuvers.yaml --out runs/maneuvers
#   sera simulate --run runs/maneuvers --row knee      # flies the base scenario
#
# Measured (60 x 50, seed 1, 2 threads on a shared machine, 124 s; 18360
# flights): 5 rows on the front, all meeting every hard goal on all six
# maneuvers; the knee (row 1) scores tracking 3.99, smoothness 0.371 (its
# worst, on the position step); on the circle alone 2.49 and 0.225, beside
# the default single-scenario knee's 3.60 and 0.031: it tracks better and is
# seven times rougher. That default knee, flown on these six (sera validate
# --scenarios this file), meets the circle, position step, yaw step and
# fast circle, and misses the pick-up (overshoot 69 deg > 10, links 1 and 2
# never settle) and the gust (position deviation 0.111 m > 0.1, settling
# 10.9 s > 10). The gust is one seeded realisation: validate flies another
# (held-out seeds), on which the maneuvers knee misses overshoot by 41 %
# (14.1 deg); tuning.noise_realisations tunes against several. With a
# 0.03 kg pick-up instead, no row meets every hard goal (the binding one:
# overshoot 11.7 deg on the pick-up).
#
# The goals are the default ones (tracking and smoothness soft; overshoot,
# settling, tracking start, position deviation, tilt, rotor band hard).
# Every maneuver flies in SIMD lanes, the pick-up too (its payload event
# splits the lane's sample interval, as flying alone does). The front does
# not depend on the thread or lane count.
tuning:
  population: 60
  generations: 50
  seed: 1
  scenarios:
    # The seed's §5.5 task: x = sin(0.2 t), y = cos(0.2 t), z = 1 m, arm A -> B.
    - name: circle
    # A position step from hover at 1 m to (1, 0, 1.5) m, through the base's
    # 5 s minimum-jerk approach (the arm steps A -> B at once).
    - name: position step
      duration_s: 20
      initial: {position_m: [0, 0, 1]}
      reference:
        x: {offset_m: 1, amplitude_m: 0}
        y: {offset_m: 0, amplitude_m: 0}
        z: {offset_m: 1.5, amplitude_m: 0}
    # The circle with a 30 deg yaw reference.
    - name: yaw step
      reference:
        yaw: {offset_deg: 30}
    # The circle three times as fast (0.6 rad/s: 0.6 m/s, 0.36 m/s^2).
    - name: fast circle
      reference:
        x: {frequency_rad_s: 0.6}
        y: {frequency_rad_s: 0.6}
    # The circle with a 0.02 kg payload picked up at 3 s, while the arm
    # moves, unknown to the controller's model (the joint loops must reject
    # its weight). Early, because the joints' settling goal is measured from
    # t = 0: a pick-up after 10 s that moves a joint by more than its 0.5 deg
    # band could never meet it.
    - name: pick-up
      payload_events: [{time_s: 3, payload_kg: 0.02}]
    # Hover at (0, 0, 1) m with the arm at B in a gust from 1 s to 6 s: a
    # 0.3 N mean push in x and a first-order gust of 0.4 N (x, y) and 0.2 N
    # (z) standard deviation with a 1 s correlation time; then calm, for the
    # joints to settle by 10 s as the settling goal asks.
    - name: hover in a gust
      duration_s: 20
      initial: {position_m: [0, 0, 1], joints_deg: [0, 45, 45]}
      reference:
        x: {offset_m: 0, amplitude_m: 0}
        y: {offset_m: 0, amplitude_m: 0}
        z: {offset_m: 1, amplitude_m: 0}
        approach_s: 0
      disturbance:
        type: gust
        force_n: [0.3, 0, 0]
        gust_force_std_n: [0.4, 0.4, 0.2]
        gust_time_constant_s: 1.0
        start_s: 1
        end_s: 6
