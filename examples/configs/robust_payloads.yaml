# Robust tuning of the default airframe's arm (the embedded default: PX4
# x500 body, rotor limits on, the seed's §5.5 task with its approach) over four payloads that
# the controller's model does not know: 0, 0.1, 0.2, 0.3 kg (what
# `sera tune --payloads 0,0.1,0.2,0.3` flies). Each goal takes its worst value
# over the four plants.
#
# The default goals, with one change: joint overshoot <= 40 deg instead of 10.
# The computed torque uses the nominal model, so the unknown payload's
# gravity torque (about 0.3 kg x 9.81 x 0.3 m = 0.88 N m at joint 1) is an
# acceleration disturbance the joint PID must reject.
#
# Measured on the default airframe (60 x 50, seed 1, 2 threads, 36.7 s): no
# row meets every hard goal; the report names the binding ones, overshoot
# 62.2 deg > 40 deg and settling 31 s > 10 s, both at 0.3 kg. A controller
# that knows its payload meets the default 10 deg at 0, 0.1 and 0.2 kg:
# robust_payloads_known.yaml.
#
#   sera tune --config examples/configs/robust_payloads.yaml --out runs/robust
#   sera simulate --run runs/robust --row knee --plant 3     # fly it at 0.3 kg
tuning:
  population: 60
  generations: 50
  seed: 1
  plants:
    - {name: payload 0 kg, payload_kg: 0.0, payload_known: false}
    - {name: payload 0.1 kg, payload_kg: 0.1, payload_known: false}
    - {name: payload 0.2 kg, payload_kg: 0.2, payload_known: false}
    - {name: payload 0.3 kg, payload_kg: 0.3, payload_known: false}
  goals:
    - {type: tracking}
    - {type: smoothness}
    - {type: smoothness, max: 100, hard: true}   # no chatter
    - {type: max_position_deviation, max_m: 0.1, hard: true}
    - {type: tracking_start, max_s: 10, hard: true}
    - {type: overshoot, max_deg: 40, hard: true}
    - {type: settling_time, max_s: 10, hard: true}
    - {type: max_tilt, max_deg: 45, hard: true}
    - {type: saturation_time, max_share: 0.02, hard: true}
    - {type: min_altitude, min_m: 0.3, hard: true}
    - {type: rotor_forces, min_n: 0, max_n: 8.54858, hard: true}   # the x500's rotors push only, <= 8.55 N
    - {type: poles, max_spectral_radius: 0.999999, hard: true}   # stable as linearised, at hover and along the path
