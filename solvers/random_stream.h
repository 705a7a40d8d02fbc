#pragma once
// sera's one random generator: reproducible streams keyed by (seed, stream
// id, substream id), used by the solvers and by the learning layer.

#include <array>
#include <concepts>
#include <cstdint>
#include <stdexcept>

namespace sera::solvers {

/// The seed of stream `stream` (a run, a case) of an experiment seeded with
/// `seed`: stream i's numbers depend only on (seed, i), so parallel runs give
/// the same results for any thread count and order. Two SplitMix64 rounds
/// (Steele, Lea & Flood 2014) of the seed mixed with the stream id.
std::uint64_t StreamSeed(std::uint64_t seed, std::uint64_t stream);

/// RandomStream is a small, fast generator (xoshiro256**, Blackman & Vigna
/// 2021) whose starting state is derived from a seed and two stream ids with
/// SplitMix64. Use one stream per independent piece of parallel work, keyed
/// by what the work is (e.g. generation t, offspring pair k), so that the
/// numbers each piece draws do not depend on which thread runs it or in what
/// order: the whole generator state of a run is then just its seed and
/// counters. Uniform01() and UniformInt() are computed here, not by <random>
/// distributions, so streams are identical on every platform. It satisfies
/// UniformRandomBitGenerator.
///
///   sera::solvers::RandomStream rng(seed, generation, pair);
///   double u = rng.Uniform01();          // in [0, 1)
///   std::uint64_t i = rng.UniformInt(std::uint64_t{60});  // in [0, 60), exactly uniform
///   int a = rng.UniformInt(4);           // the type of its argument
class RandomStream {
 public:
  using result_type = std::uint64_t;

  /// The stream (seed, 0, 0): one generator per run seeded by StreamSeed.
  explicit RandomStream(std::uint64_t seed) : RandomStream(seed, 0, 0) {}
  RandomStream(std::uint64_t seed, std::uint64_t stream, std::uint64_t substream);

  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type operator()() { return Next(); }

  /// Next 64 random bits.
  std::uint64_t Next();
  /// Uniform double in [0, 1) with 53 random bits.
  double Uniform01();
  /// Uniform integer in [0, n), exactly uniform (Lemire 2019); n >= 1.
  std::uint64_t UniformInt(std::uint64_t n);
  /// The same for any integer type, returned in that type; n >= 1.
  template <std::integral T>
    requires(!std::same_as<T, std::uint64_t> && !std::same_as<T, bool>)
  T UniformInt(T n) {
    if (n < 1) throw std::invalid_argument("RandomStream::UniformInt: expected n >= 1");
    return static_cast<T>(UniformInt(static_cast<std::uint64_t>(n)));
  }
  /// True with probability p.
  bool Bernoulli(double p) { return Uniform01() < p; }

 private:
  std::array<std::uint64_t, 4> state_;
};

}  // namespace sera::solvers
