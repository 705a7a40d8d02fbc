# Free flight and fall: no controller (w = 0) for 2 s from a tossed, tilted,
# spinning state with the arm moving. Physically consistent (slender-rod) link
# inertias, so the run has no warning. Useful to watch the dynamics alone:
# the centre of mass falls at g while the arm swings the body around it.
plant:
  links:
    - {length_m: 0.1, mass_kg: 0.1, inertia_diag_kgm2: [2.0e-6, 8.43e-5, 8.43e-5]}
    - {length_m: 0.1, mass_kg: 0.1, inertia_diag_kgm2: [2.0e-6, 8.43e-5, 8.43e-5]}
    - {length_m: 0.1, mass_kg: 0.1, inertia_diag_kgm2: [2.0e-6, 8.43e-5, 8.43e-5]}
controller:
  type: none
scenario:
  duration_s: 2.0
  initial:
    position_m: [0.0, 0.0, 10.0]
    attitude_deg: [10.0, -5.0, 30.0]
    joints_deg: [-45.0, 45.0, 45.0]
    velocity_mps: [0.5, 0.0, 1.0]
    attitude_rate_deg_s: [20.0, -10.0, 5.0]
    joint_rates_deg_s: [90.0, -120.0, 60.0]
simulation:
  integrator: cvode-bdf
  cvode_relative_tolerance: 1.0e-9
  cvode_absolute_tolerance: 1.0e-11
