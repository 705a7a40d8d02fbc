#pragma once
// Reproducible random streams keyed by (seed, stream id, substream id).

#include <array>
#include <cstdint>

namespace sera::solvers {

/// RandomStream is a small, fast generator (xoshiro256**, Blackman & Vigna
/// 2021) whose starting state is derived from a seed and two stream ids with
/// SplitMix64 (Steele, Lea & Flood 2014). Use one stream per independent piece
/// of parallel work, keyed by what the work is (e.g. generation t, offspring
/// pair k), so that the numbers each piece draws do not depend on which thread
/// runs it or in what order: the whole generator state of a run is then just
/// its seed and counters. Uniform01() and UniformInt() are computed here, not
/// by <random> distributions, so streams are identical on every platform.
///
///   sera::solvers::RandomStream rng(seed, generation, pair);
///   double u = rng.Uniform01();          // in [0, 1)
///   std::uint64_t i = rng.UniformInt(60);  // in [0, 60)
class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t stream, std::uint64_t substream);

  /// Next 64 random bits.
  std::uint64_t Next();
  /// Uniform double in [0, 1) with 53 random bits.
  double Uniform01();
  /// Uniform integer in [0, n), exactly uniform (Lemire 2019); n >= 1.
  std::uint64_t UniformInt(std::uint64_t n);

 private:
  std::array<std::uint64_t, 4> state_;
};

}  // namespace sera::solvers
