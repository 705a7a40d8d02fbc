#include "sera/tuning/reference_table.h"

namespace sera::tuning {

ReferenceTable::ReferenceTable(const Scenario& scenario) : scenario_(scenario) {
  const int samples = scenario_.num_samples();
  if (samples > kMaxTabulatedSamples) return;
  values_.resize(static_cast<size_t>(samples + 1) * kPerSample);
  ReferenceSample r;
  for (int k = 0; k <= samples; ++k) {
    scenario_.Sample(k * scenario_.sample_time_s, &r);  // the stepper's t_k = k T_s
    double* v = values_.data() + static_cast<size_t>(k) * kPerSample;
    for (int a = 0; a < 3; ++a) v[a] = r.position[a], v[3 + a] = r.velocity[a], v[6 + a] = r.acceleration[a];
    v[9] = r.yaw;
    v[10] = r.yaw_rate;
  }
}

void ReferenceTable::Sample(int k, ReferenceSample* sample) const {
  if (static_cast<size_t>(k) * kPerSample >= values_.size()) {
    scenario_.Sample(k * scenario_.sample_time_s, sample);
    return;
  }
  ReferenceSample& r = *sample;
  const double* v = values_.data() + static_cast<size_t>(k) * kPerSample;
  for (int a = 0; a < 3; ++a) r.position[a] = v[a], r.velocity[a] = v[3 + a], r.acceleration[a] = v[6 + a];
  r.yaw = v[9];
  r.yaw_rate = v[10];
  // Joints: the constant reference, as Scenario::Sample sets them.
  r.joints = scenario_.joint_reference_rad;
  r.joint_rates.setZero(scenario_.joint_reference_rad.size());
}

}  // namespace sera::tuning
