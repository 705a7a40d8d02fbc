#pragma once
// The scenario's references at every sample t_k = k T_s, computed once per
// simulator and read by each of its flights: every flight of a tuning flies
// the same scenario, so its sines and cosines need not be taken thousands of
// times over. Sample(k) is bit for bit Scenario::Sample(k T_s) (the same
// function at the same time; tested). Scenarios longer than
// kMaxTabulatedSamples are not tabulated: Sample computes those on the spot.
//
//   ReferenceTable table(scenario);
//   table.Sample(k, &reference);   // = scenario.Sample(k * scenario.sample_time_s, &reference)

#include <vector>

#include "sera/tuning/scenario.h"

namespace sera::tuning {

class ReferenceTable {
 public:
  /// 200,001 samples of 11 values: 18 MB at most.
  static constexpr int kMaxTabulatedSamples = 200'000;

  explicit ReferenceTable(const Scenario& scenario);

  /// The reference at sample k >= 0 (t = k T_s) into *sample, whose vectors
  /// keep their storage (no heap allocation once sized).
  void Sample(int k, ReferenceSample* sample) const;
  bool tabulated() const { return !values_.empty(); }

 private:
  static constexpr int kPerSample = 11;  // position, velocity, acceleration (3 each), yaw, yaw rate
  Scenario scenario_;
  std::vector<double> values_;  // kPerSample per sample k = 0..K
};

}  // namespace sera::tuning
