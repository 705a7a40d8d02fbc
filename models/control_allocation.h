#pragma once
// Control allocation: the four rotor forces f in [f_min, f_max] that produce
// a demanded wrench w = [f_z, mu_phi, mu_theta, mu_psi] through the mixing
// Xi of (5.18), and what to give up when no such forces exist.
//
// kPriority allocates by priority, as PX4's multirotor mixer does: roll and
// pitch torque first, then collective thrust, yaw last. With the unlimited
// solution f* = Xi^-1 w split as f* = t0 + a + y (t0 = f_z / 4 on every
// rotor, a the roll/pitch part, y the yaw part), it returns
// f = t 1 + s a + k y where, in this order,
//   s in [0, 1] is as large as the box allows (some yaw k in [0, 1] may help),
//   t is as close to t0 as s allows,
//   k in [0, 1] is as large as s and t allow.
// A demand inside the box is reproduced exactly (s = k = 1, t = t0). Every
// returned force lies in [f_min, f_max].
// kClip clips each rotor force on its own (the seed-era behaviour): roll,
// pitch, thrust and yaw all change at once when one rotor saturates.
//
//   ControlAllocator allocator(RotorMixing(0.246, 0.016), {0.0, 8.55}, AllocationMode::kPriority);
//   Allocation a = allocator.Allocate(wrench);  // a.forces inside the band
//   Eigen::Vector4d produced = allocator.mixing().Wrench(a.forces);

#include <string>

#include <Eigen/Core>

#include "sera/models/rotor_mixing.h"

namespace sera::models {

enum class AllocationMode { kPriority, kClip };

/// YAML names "priority" and "clip".
const char* ToString(AllocationMode mode);
/// Throws std::invalid_argument naming `field` and the allowed names.
AllocationMode ParseAllocationMode(const std::string& name, const std::string& field);

/// The force band of one rotor (N): f_min <= f <= f_max.
struct RotorBand {
  double min_n = 0.0;
  double max_n = 0.0;
  /// Throws std::invalid_argument naming `field` unless 0 <= min_n < max_n, both finite.
  void Validate(const std::string& field) const;
};

struct Allocation {
  Eigen::Vector4d forces;            ///< allocated rotor forces (N), inside the band
  Eigen::Vector4d demanded_forces;   ///< Xi^-1 w (N), before allocation
  bool saturated = false;            ///< the demand was outside the band
  double roll_pitch_fraction = 1.0;  ///< s (priority); 1 when the demand fits
  double yaw_fraction = 1.0;         ///< k (priority); 1 when the demand fits
};

class ControlAllocator {
 public:
  /// Throws std::invalid_argument for an invalid band.
  ControlAllocator(const RotorMixing& mixing, const RotorBand& band, AllocationMode mode);

  Allocation Allocate(const Eigen::Vector4d& wrench) const;
  const RotorMixing& mixing() const { return mixing_; }
  const RotorBand& band() const { return band_; }
  AllocationMode mode() const { return mode_; }

 private:
  Allocation Priority(const Eigen::Vector4d& wrench, const Eigen::Vector4d& demanded) const;

  RotorMixing mixing_;
  RotorBand band_;
  AllocationMode mode_;
};

}  // namespace sera::models
