# Robust tuning of the default airframe's arm (the embedded default: PX4
# x500 body, rotor limits on, the seed's §5.5 task with its approach) over
# three payloads that the controller's model knows (payload_known: true: its
# computed torque includes each plant's payload, as a controller told what
# it carries): 0, 0.1, 0.2 kg (thrust-to-weight 1.39 at 0.2 kg), under the
# default goals spelled out. Beside robust_payloads.yaml (the payload
# unknown), it shows what knowing the payload buys.
#
# Measured (60 x 50, seed 1, 2 threads, 21.3 s): all 60 front rows meet
# every hard goal; the knee at 0.2 kg demands 4.26 ... 7.88 N of the 8.55 N
# and tracks within 0.0055 m after 10 s (docs/tuning.md, "Measured").
#
#   sera tune --config examples/configs/robust_payloads_known.yaml --out runs/robust-known
#   sera simulate --run runs/robust-known --row knee --plant 2    # fly it at 0.2 kg
tuning:
  population: 60
  generations: 50
  seed: 1
  plants:
    - {name: payload 0 kg, payload_kg: 0.0, payload_known: true}
    - {name: payload 0.1 kg, payload_kg: 0.1, payload_known: true}
    - {name: payload 0.2 kg, payload_kg: 0.2, payload_known: true}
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
