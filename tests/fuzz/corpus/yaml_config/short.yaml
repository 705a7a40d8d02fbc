scenario:
  duration_s: 4
  sample_time_s: 0.02
tuning:
  population: 12
  generations: 2
  seed: 7
strict: false
