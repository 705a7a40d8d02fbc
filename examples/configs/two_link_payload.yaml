# A two-link arm carrying a payload, tuned against the default tuning goals.
# Links: 0.15 m, 0.08 kg, slender rods of radius 5 mm: about their CoG
# I_x = m r^2 / 2 = 1.0e-6 kg m^2, I_y = I_z = m L^2 / 12 = 1.5e-4 kg m^2.
# Payload: 0.2 kg at the end effector, known to the controller's model (the
# plant's payload is copied into it). Body, rotors, controller and scenario:
# the embedded default's (the PX4 x500 airframe with its rotor limits, the
# §5.5 task with its 5 s approach, the arm A = [-45, 45] deg -> B = [0, 45]
# deg).
#
#   sera tune --config examples/configs/two_link_payload.yaml --out runs/two-link
#   sera simulate --run runs/two-link --row knee
plant:
  links:
    - {length_m: 0.15, mass_kg: 0.08, inertia_diag_kgm2: [1.0e-6, 1.5e-4, 1.5e-4]}
    - {length_m: 0.15, mass_kg: 0.08, inertia_diag_kgm2: [1.0e-6, 1.5e-4, 1.5e-4]}
  payload_kg: 0.2
tuning:
  population: 60
  generations: 50
  seed: 1
  # The default goals, spelled out: soft tracking and smoothness (the
  # objectives), hard requirements a flying arm must meet, the rotors' band
  # among them.
  goals:
    - {type: tracking}
    - {type: smoothness}
    - {type: smoothness, max: 100, hard: true}   # no chatter
    - {type: max_position_deviation, max_m: 0.1, hard: true}
    - {type: tracking_start, max_s: 10, hard: true}
    - {type: overshoot, max_deg: 10, hard: true}
    - {type: settling_time, max_s: 10, hard: true}
    - {type: max_tilt, max_deg: 45, hard: true}
    - {type: saturation_time, max_share: 0.02, hard: true}
    - {type: min_altitude, min_m: 0.3, hard: true}
    - {type: rotor_forces, min_n: 0, max_n: 8.54858, hard: true}   # the x500's rotors push only, <= 8.55 N
    - {type: poles, max_spectral_radius: 0.999999, hard: true}   # stable as linearised, at hover and along the path
