#include "sera/learning/statistics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sera::learning {

std::string MeanSd::ToString(int digits) const {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "%.*f \u00b1 %.*f", digits, mean, digits, sd);
  return buffer;
}

MeanSd Summarize(std::span<const double> values) {
  MeanSd s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) return s;
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(s.n);
  double squares = 0.0;
  for (double v : values) squares += (v - s.mean) * (v - s.mean);
  s.sd = s.n > 1 ? std::sqrt(squares / static_cast<double>(s.n - 1)) : 0.0;
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  s.min = *lo;
  s.max = *hi;
  return s;
}

}  // namespace sera::learning
