#pragma once
// The one bound on a thread count that every part of sera takes: 0 (all
// cores) to kMaxThreads, so that no input asks OpenMP for a million threads.
//
//   if (!solvers::ValidThreadCount(threads))
//     throw std::invalid_argument(solvers::ThreadCountError("--threads", threads));

#include <string>

namespace sera::solvers {

inline constexpr int kMaxThreads = 4096;

/// Whether threads is in [0, kMaxThreads].
inline bool ValidThreadCount(long long threads) { return threads >= 0 && threads <= kMaxThreads; }

/// "<field>: expected 0..4096 (0: all cores), got <threads>".
inline std::string ThreadCountError(const std::string& field, long long threads) {
  return field + ": expected 0.." + std::to_string(kMaxThreads) + " (0: all cores), got " + std::to_string(threads);
}

}  // namespace sera::solvers
