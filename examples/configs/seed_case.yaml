# The seed's idealised case, unchanged: Table 5.1's airframe with rotors that
# give any force (no limits), the §5.5 scenario with its 2.2 m initial step
# (no approach), the cascaded PID without tilt limit or feed-forward, and
# manual gain set 4. Every seed reproduction (Fig. 5.4, Tables 5.3-5.6, the
# compare table, ch. 2) flies this case.
#
#   sera simulate --config examples/configs/seed_case.yaml --gains set4
#
# It is not the default because no vehicle flies it: set 4 demands rotor
# forces of -18.5 ... +33.5 N (hover is 5.6 N per rotor); sera prints a
# warning and metrics.json says within_rotor_limits: false. The embedded
# default (toolbox/config/default_config.yaml) is a physical airframe.
plant:
  body:
    mass_kg: 2.0
    inertia_diag_kgm2: [1.24, 1.24, 2.48]
    rotor_arm_length_m: 0.1
    thrust_factor: 3.13e-5
    drag_factor: 7.5e-7
  # Table 5.1's link inertia breaks the triangle inequality of rigid bodies
  # (0.0025 + 0.0025 < 0.0075); sera warns and flies it as given.
  links:
    - {length_m: 0.1, mass_kg: 0.1, inertia_diag_kgm2: [0.0025, 0.0025, 0.0075]}
    - {length_m: 0.1, mass_kg: 0.1, inertia_diag_kgm2: [0.0025, 0.0025, 0.0075]}
    - {length_m: 0.1, mass_kg: 0.1, inertia_diag_kgm2: [0.0025, 0.0025, 0.0075]}
  payload_kg: 0
  # Off: the seed's rotors. The band [0, total weight] is still what
  # feasibility is measured against.
  rotor_force_limits: {enabled: false, min_n: 0, max_n: null}
controller:
  gains: set4
  tilt_limit_deg: null
  reference_acceleration_feedforward: false
  allocation: clip
scenario:
  reference:
    approach_s: 0
