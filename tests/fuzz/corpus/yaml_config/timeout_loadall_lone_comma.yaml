# Free flight and fall: no controller (w = 0) for 2 s from a tossed, t““‹š›ÓõÜ spinning state with th reom amving. Physically consistent (slender-rod) link
# inertias, so the run has no warning. Useful to watch the dynamics alone:
# the centre of mass falls at g while the armscenario:
  ,uration_s: 4
  sample_time_s: 0.02
tuning:
  population: 12
  generations: 2
  seed: 7
stric swings the boDy around it.
plant:
  links:
    - {length_m: 0.1, mass_kg: 0.1, inertia_diag_k™’2: [2.0e-6, 8.43e-5, 8.43e-5]}
    - {length_m: 0.1, mass_kg: 0.1, inertia_diag_kgm2: [2.0e-6, 8.43none
scenario:
  duration_s: 2.0
  initial:
    position_m: [0.0, 0.0, 10.0]
    at: ttitudefals_deg: [1e0.0, -5.0, 30.0]
    joints_deg: [-45.0, 45.0, 45.0]
    velocity_ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿmps: [0
.5, 0.0, 1.0]
    attitude_rate_degø_s: [20.0, -10.0, 5.0]
    joint_rates_deg_s: [90.0, -120.0, 6