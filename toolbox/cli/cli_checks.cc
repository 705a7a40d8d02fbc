#include "sera/toolbox/cli/cli_checks.h"
#include "sera/solvers/thread_count.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace sera::toolbox {
namespace {

std::string Short(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.10g", v);
  return buffer;
}

bool ParseDouble(const std::string& text, double* value) {
  if (text.empty() || text.find_first_not_of("0123456789.eE+-") != std::string::npos) return false;
  const char* begin = text.data() + (text[0] == '+' ? 1 : 0);
  const auto [end, error] = std::from_chars(begin, text.data() + text.size(), *value);
  return error == std::errc() && end == text.data() + text.size() && std::isfinite(*value);
}

}  // namespace

CLI::Validator Within(double low, double high, Bound lower) {
  const std::string range = (lower == Bound::kOpen ? "(" : "[") + Short(low) + ", " + Short(high) + "]";
  return CLI::Validator(
      [=](std::string& input) -> std::string {
        double v = 0.0;
        const bool ok = ParseDouble(input, &v) && (lower == Bound::kOpen ? v > low : v >= low) && v <= high;
        return ok ? std::string() : "expected a number in " + range + ", got '" + input + "'";
      },
      "in " + range);
}

CLI::Validator IntegerWithin(long long low, long long high) {
  const std::string range = "[" + std::to_string(low) + ", " + std::to_string(high) + "]";
  return CLI::Validator(
      [=](std::string& input) -> std::string {
        long long v = 0;
        const char* begin = input.data() + (!input.empty() && input[0] == '+' ? 1 : 0);
        const auto [end, error] = std::from_chars(begin, input.data() + input.size(), v);
        const bool ok = !input.empty() && error == std::errc() && end == input.data() + input.size() && v >= low &&
                        v <= high;
        return ok ? std::string() : "expected an integer in " + range + ", got '" + input + "'";
      },
      "in " + range);
}

CLI::Validator ThreadCount() { return IntegerWithin(0, solvers::kMaxThreads); }

namespace {
// `text` in single quotes, where a shell takes every byte as it is ('\'' for a quote).
std::string SingleQuoted(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// How sera was started (SetInvokedAs).
std::string& Invoked() {
  static std::string invoked = "sera";
  return invoked;
}
}  // namespace

std::string ShellWord(const std::string& text) {
  const bool plain = !text.empty() && text.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                             "0123456789_./-+=:,@%") == std::string::npos;
  return plain ? text : SingleQuoted(text);
}

void SetInvokedAs(const char* argv0) {
  if (argv0 == nullptr || *argv0 == '\0') return;
  // The first word of a command: one with '=' would read as an assignment.
  const std::string word = argv0;
  Invoked() = word.find('=') == std::string::npos ? ShellWord(word) : SingleQuoted(word);
}

const std::string& InvokedAs() { return Invoked(); }

CLI::Validator NonEmpty() {
  return CLI::Validator(
      [](std::string& input) -> std::string { return input.empty() ? "expected a value, got an empty string" : ""; },
      "");
}

void AddOutputOptions(CLI::App* cmd, std::string* out, bool* overwrite, const std::string& help) {
  cmd->add_option("--out", *out, help)->check(NonEmpty());
  cmd->add_flag("--overwrite", *overwrite,
                "write into an existing, non-empty --out (files of the same name are replaced; without it such a "
                "folder is refused)");
}

CLI::Validator Positive() {
  return CLI::Validator(
      [](std::string& input) -> std::string {
        double v = 0.0;
        return ParseDouble(input, &v) && v > 0.0 ? std::string() : "expected a finite number > 0, got '" + input + "'";
      },
      "> 0");
}

CLI::Validator NonNegative() {
  return CLI::Validator(
      [](std::string& input) -> std::string {
        double v = 0.0;
        return ParseDouble(input, &v) && v >= 0.0 ? std::string()
                                                  : "expected a finite number >= 0, got '" + input + "'";
      },
      ">= 0");
}

CLI::Validator SeedValue() {
  return CLI::Validator(
      [](std::string& input) -> std::string {
        std::uint64_t v = 0;
        const auto [end, error] = std::from_chars(input.data(), input.data() + input.size(), v);
        const bool ok = !input.empty() && input.find_first_not_of("0123456789") == std::string::npos &&
                        error == std::errc() && end == input.data() + input.size();
        return ok ? std::string() : "expected a seed in [0, 18446744073709551615] (decimal digits), got '" + input + "'";
      },
      "seed");
}

}  // namespace sera::toolbox
