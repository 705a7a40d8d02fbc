# A physically consistent airframe with rotor force limits on, flying the
# seed's §5.5 scenario (circle x = sin(0.2t), y = cos(0.2t), z = 1 from
# p = [0, 0, 3] m; arm A = [-45, 45, 45] deg -> B = [0, 45, 45] deg, 32 s).
#
# Body: the 0.468 kg quadrotor of T. Luukkonen, "Modelling and control of
# quadcopter", Aalto University, 2011 (m = 0.468 kg, l = 0.225 m,
# I = diag(4.856e-3, 4.856e-3, 8.801e-3) kg m^2, thrust factor k = 2.980e-6,
# drag factor b = 1.140e-7). The rotor limit f_max = 4 N per rotor is our
# assumption (thrust-to-weight about 2.9 with the arm), not the paper's.
# Arm: three 0.1 m carbon-tube links of 0.03 kg each, slender-rod inertias
# about their CoG (I_y = I_z = m L^2 / 12, I_x = m r^2 / 2 with r = 5 mm).
# Gains: hand-tuned for this airframe (inner attitude loop about four times
# faster than the position loop, joints critically damped), with a 30 deg
# tilt limit so that the 2.2 m initial error does not saturate the rotors.
plant:
  body:
    mass_kg: 0.468
    inertia_diag_kgm2: [4.856e-3, 4.856e-3, 8.801e-3]
    rotor_arm_length_m: 0.225
    thrust_factor: 2.980e-6
    drag_factor: 1.140e-7
  links:
    - {length_m: 0.1, mass_kg: 0.03, inertia_diag_kgm2: [3.75e-7, 2.5e-5, 2.5e-5]}
    - {length_m: 0.1, mass_kg: 0.03, inertia_diag_kgm2: [3.75e-7, 2.5e-5, 2.5e-5]}
    - {length_m: 0.1, mass_kg: 0.03, inertia_diag_kgm2: [3.75e-7, 2.5e-5, 2.5e-5]}
  rotor_force_limits:
    enabled: true
    min_n: 0.0
    max_n: 4.0
controller:
  tilt_limit_deg: 30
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
    kp_phi: 60.0
    ki_phi: 0.0
    kd_phi: 15.0
    kp_theta: 60.0
    ki_theta: 0.0
    kd_theta: 15.0
    kp_psi: 20.0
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
