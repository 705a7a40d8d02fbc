#pragma once
// The seeded random generator of the learning layer.

#include <bit>
#include <cstdint>

namespace sera::learning {

// SplitMix64 (Steele, Lea & Flood 2014): one step of the mixer. Used to seed
// Rng and to derive independent per-run streams.
inline std::uint64_t SplitMix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Seed of stream `stream` (a run, a case) of an experiment seeded with
// `seed`. Stream i's numbers depend only on (seed, i), so parallel runs give
// the same results for any thread count and order.
inline std::uint64_t StreamSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t x = seed ^ (0xD1B54A32D192ED03ull * (stream + 1));
  SplitMix64(x);
  return SplitMix64(x);
}

// xoshiro256++ (Blackman & Vigna 2019): a small, fast generator with 256 bits
// of state, seeded by SplitMix64. Satisfies UniformRandomBitGenerator, so it
// also works with <random> distributions.
//
// Use one per run (StreamSeed) and pass it by reference to whatever draws:
//
//   learning::Rng rng(learning::StreamSeed(seed, run));
//   if (rng.Bernoulli(0.1)) { int a = rng.UniformInt(4); }
class Rng {
 public:
  using result_type = std::uint64_t;

  explicit Rng(std::uint64_t seed) {
    for (std::uint64_t& word : s_) word = SplitMix64(seed);
  }

  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }

  result_type operator()() {
    const std::uint64_t result = std::rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = std::rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>((*this)() >> 11) * 0x1.0p-53; }

  // Uniform integer in [0, n), n >= 1 (Lemire's multiply-shift; the bias is
  // below 2^-32 for the small n used here).
  int UniformInt(int n) {
    return static_cast<int>((((*this)() >> 32) * static_cast<std::uint64_t>(n)) >> 32);
  }

  // True with probability p.
  bool Bernoulli(double p) { return Uniform() < p; }

 private:
  std::uint64_t s_[4];
};

}  // namespace sera::learning
