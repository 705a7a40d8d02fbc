#pragma once
// Option checks for the `sera` commands whose messages a user can read:
// bounds printed as written ("expected a number in (0, 1], got 0"), not
// CLI11's "Value 0 not in range 0.000000 to 1.000000" or its 309-digit
// DBL_MAX; seeds that refuse "-1" instead of wrapping it to 2^64 - 1.
//
//   cmd->add_option("--alpha", a.alpha, "learning rate in (0, 1]")->check(Within(0.0, 1.0, Bound::kOpen));
//   cmd->add_option("--seed", a.seed, "seed")->check(SeedValue());

#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

namespace sera::toolbox {

enum class Bound { kClosed, kOpen };

/// A number in [low, high] (or (low, high] with kOpen below), finite.
CLI::Validator Within(double low, double high, Bound lower = Bound::kClosed);
/// An integer in [low, high], written in decimal digits.
CLI::Validator IntegerWithin(long long low, long long high);
/// --threads of every command: an integer in [0, solvers::kMaxThreads].
CLI::Validator ThreadCount();
/// A finite number > 0.
CLI::Validator Positive();
/// A finite number >= 0.
CLI::Validator NonNegative();
/// A value that is not empty ("--out ''" would otherwise fall back to the
/// default folder, "--minimise ''" to the knee, without a word).
CLI::Validator NonEmpty();

/// The one rule for a command's output: `--out` (never empty; `help` says
/// what goes there and the default) and `--overwrite`, without which an
/// existing, non-empty folder (or file) is refused (ClaimRunFolder).
///
///   AddOutputOptions(cmd, &a->out, &a->overwrite, "output folder (runs/tune-<timestamp>)");
void AddOutputOptions(CLI::App* cmd, std::string* out, bool* overwrite, const std::string& help);

/// `text` as one POSIX shell word, for the commands sera prints for a user
/// to copy ("fly the knee with: sera simulate --run 'my run' ..."): plain
/// words as they are, anything else in single quotes ('\'' for a quote).
std::string ShellWord(const std::string& text);

/// How the user started sera, as one shell word: argv[0] as given ("sera"
/// from PATH, "build/release/sera" from a checkout), so that the commands
/// sera prints to copy run as printed. "sera" until SetInvokedAs.
void SetInvokedAs(const char* argv0);
const std::string& InvokedAs();

/// A seed: decimal digits only, 0 .. 18446744073709551615 (no sign: "-1"
/// would otherwise wrap around).
CLI::Validator SeedValue();

}  // namespace sera::toolbox
