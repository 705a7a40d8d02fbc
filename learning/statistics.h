#pragma once
// Mean and standard deviation over repeated seeded runs.

#include <span>
#include <string>

namespace sera::learning {

// Sample statistics of n values: mean, standard deviation (n - 1 in the
// denominator; 0 for a single value), minimum and maximum.
//
//   std::vector<double> resets = {0, 1, 2};
//   learning::MeanSd s = learning::Summarize(resets);  // s.mean == 1, s.sd == 1
//   std::string text = s.ToString(1);                  // "1.0 ± 1.0"
struct MeanSd {
  double mean = 0.0;
  double sd = 0.0;
  double min = 0.0;
  double max = 0.0;
  int n = 0;

  // "mean ± sd" with `digits` decimals.
  std::string ToString(int digits) const;
};

// Summary of `values`; n == 0 gives all zeros.
MeanSd Summarize(std::span<const double> values);

}  // namespace sera::learning
