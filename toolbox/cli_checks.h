#pragma once
// Option checks for the `sera` commands whose messages a user can read:
// bounds printed as written ("expected a number in (0, 1], got 0"), not
// CLI11's "Value 0 not in range 0.000000 to 1.000000" or its 309-digit
// DBL_MAX; seeds that refuse "-1" instead of wrapping it to 2^64 - 1.
//
//   cmd->add_option("--alpha", a.alpha, "learning rate in (0, 1]")->check(Within(0.0, 1.0, Bound::kOpen));
//   cmd->add_option("--seed", a.seed, "seed")->check(SeedValue());

#include <string>

#include <CLI/CLI.hpp>

namespace sera::toolbox {

enum class Bound { kClosed, kOpen };

/// A number in [low, high] (or (low, high] with kOpen below), finite.
CLI::Validator Within(double low, double high, Bound lower = Bound::kClosed);
/// An integer in [low, high], written in decimal digits.
CLI::Validator IntegerWithin(long long low, long long high);
/// A finite number > 0.
CLI::Validator Positive();
/// A finite number >= 0.
CLI::Validator NonNegative();
/// A seed: decimal digits only, 0 .. 18446744073709551615 (no sign: "-1"
/// would otherwise wrap around).
CLI::Validator SeedValue();

}  // namespace sera::toolbox
