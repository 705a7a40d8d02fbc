#pragma once
// Gain sets around a config's own, each gain scaled by a factor in
// [0.3, 3] drawn log-uniformly (seeded): on the built-in maneuvers some meet
// every hard goal, most miss one or more. With first_unscaled, column 0 is
// the config's gains themselves and the draws start at column 1.
#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "sera/toolbox/config/simulation_config.h"

namespace sera::toolbox::test_fixtures {

inline Eigen::MatrixXd ScatteredGains(const SimulationConfig& c, int count, std::uint64_t seed,
                                      bool first_unscaled = false) {
  const Eigen::VectorXd g = c.gains.ToVector();
  Eigen::MatrixXd x(g.size(), count);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> log_factor(std::log(0.3), std::log(3.0));
  int k = 0;
  if (first_unscaled && count > 0) x.col(k++) = g;
  for (; k < count; ++k)
    for (Eigen::Index i = 0; i < g.size(); ++i) x(i, k) = g[i] * std::exp(log_factor(rng));
  return x;
}

}  // namespace sera::toolbox::test_fixtures
