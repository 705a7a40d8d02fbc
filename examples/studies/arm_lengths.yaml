# How the arm's link length and an unknown payload change what the tuners
# find: NSGA-II (population 24, 20 generations = 504 simulations, its first
# generation holding manual set 4, the rest random) against the NLopt COBYLA
# epsilon sweep on the same 504 simulations, started from set 4 with every
# gain scaled by exp(0.2 u); 3 seeds each, with the MPC as a reference row.
# The embedded default otherwise (the x500 airframe with its rotor limits,
# the seed's 32 s §5.5 task with its approach); the tuners
# trace what sera tune traces: the soft goals tracking and smoothness under
# the default hard goals (a front keeps only points that meet them all).
#
#   build/release/sera study examples/studies/arm_lengths.yaml --out runs/arm_lengths --progress
#   mpirun -np 2 build/release/sera-study-mpi examples/studies/arm_lengths.yaml --out runs/arm_lengths_mpi
#
# The committed report of one run is examples/studies/arm_lengths/report.md.
name: arm_lengths
grid:
  link_length_m: [0.05, 0.1, 0.15]
  payload_kg: [0, 0.2]
methods:
  - nsga2: {population: 24, generations: 20, initial_population: set4}
  - nlopt: {algorithm: LN_COBYLA, epsilons: 3}
  - mpc
seeds: [1, 2, 3]
