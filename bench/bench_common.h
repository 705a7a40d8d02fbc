#pragma once
// What every bench reports beside its timings: the machine's load and the
// median of repeated runs. Header-only, for the bench programs alone.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

namespace sera::bench {

/// /proc/loadavg as it reads now (the 1, 5 and 15 min loads, tasks, last pid).
inline std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string line;
  std::getline(in, line);
  return line;
}

/// The median (the mean of the middle two for an even count); NaN when empty.
inline double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace sera::bench
