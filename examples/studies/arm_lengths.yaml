# How the arm's link length and an unknown payload change what the tuners
# find: NSGA-II at a reduced population (12 x 6 generations = 72
# simulations) and the NLopt COBYLA epsilon sweep on the same 72
# simulations, 3 seeds each, with the MPC as a reference row; the seed's
# 32 s scenario (§5.5) and Table 5.1 plant otherwise.
#
#   sera study examples/studies/arm_lengths.yaml --out runs/arm_lengths --progress
#   mpirun -np 2 build/release/sera-study-mpi examples/studies/arm_lengths.yaml --out runs/arm_lengths
#
# The committed report of one run is examples/studies/arm_lengths/report.md.
name: arm_lengths
grid:
  link_length_m: [0.05, 0.1, 0.15]
  payload_kg: [0, 0.2]
methods:
  - nsga2: {population: 12, generations: 5}
  - nlopt: {algorithm: LN_COBYLA, epsilons: 3}
  - mpc
seeds: [1, 2, 3]
