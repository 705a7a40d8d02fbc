// RandomStream's integers: exactly uniform where a modulo or an unrejected
// multiply-shift is visibly biased, and the same numbers in every integer type.
#include "sera/solvers/random_stream.h"

#include <array>
#include <cstdint>
#include <stdexcept>

#include <gtest/gtest.h>

namespace sera::solvers {
namespace {

// n = 3 * 2^62: `Next() % n` puts half the draws below 2^62 (the range
// [3 * 2^62, 2^64) folds onto it), and a multiply-shift of the high 32 bits
// overflows. An exact draw puts a third in each quarter-of-2^64 bucket.
TEST(RandomStream, UniformIntIsUniformWhereModuloIsBiased) {
  RandomStream rng(7, 1, 2);
  const std::uint64_t quarter = std::uint64_t{1} << 62;
  const std::uint64_t n = 3 * quarter;
  std::array<int, 3> buckets{};
  for (int k = 0; k < 30000; ++k) {
    const std::uint64_t r = rng.UniformInt(n);
    ASSERT_LT(r, n);
    ++buckets[r / quarter];
  }
  for (int count : buckets) EXPECT_NEAR(count, 10000, 450);  // 5 standard deviations
}

TEST(RandomStream, EveryIntegerTypeDrawsTheSameNumbers) {
  RandomStream a(11, 0, 0), b(11, 0, 0), c(11);
  for (int k = 0; k < 1000; ++k) {
    const int i = a.UniformInt(9);
    EXPECT_EQ(static_cast<std::uint64_t>(i), b.UniformInt(std::uint64_t{9}));
    EXPECT_EQ(i, c.UniformInt(9));  // RandomStream(seed) is the stream (seed, 0, 0)
  }
  EXPECT_EQ(a.UniformInt(1), 0);
  EXPECT_THROW(a.UniformInt(0), std::invalid_argument);
  EXPECT_THROW(a.UniformInt(std::uint64_t{0}), std::invalid_argument);
  EXPECT_THROW(a.UniformInt(-3), std::invalid_argument);
}

TEST(RandomStream, StreamSeedsDependOnSeedAndStreamOnly) {
  EXPECT_EQ(StreamSeed(5, 3), StreamSeed(5, 3));
  EXPECT_NE(StreamSeed(5, 3), StreamSeed(5, 4));
  EXPECT_NE(StreamSeed(5, 3), StreamSeed(6, 3));
}

}  // namespace
}  // namespace sera::solvers
