#include "sera/models/control_allocation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "sera/models/yaw_range.h"

namespace sera::models {
namespace allocation {

Interval YawRange(const Parts& p, double s) {
  Interval k;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double d = p.y[j] - p.y[i];
      const double rhs = (p.hi - p.lo) + s * (p.a[i] - p.a[j]);
      if (d > 0.0) k.hi = std::min(k.hi, rhs / d);
      else if (d < 0.0) k.lo = std::max(k.lo, rhs / d);
      else if (rhs < 0.0) return {1.0, 0.0};
    }
  }
  return k;
}

YawPairs::YawPairs(const Parts& p) : width_(p.hi - p.lo) {
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      if (i == j) continue;  // d = 0, rhs = hi - lo >= 0: never empties the range
      const double d = p.y[j] - p.y[i], c = p.a[i] - p.a[j];
      if (d > 0.0) {
        upper_[uppers_++] = {d, c};
      } else if (d < 0.0) {
        lower_[lowers_++] = {d, c};
      } else {
        level_[levels_++] = c;  // d = 0 (or NaN): YawRange's last branch
      }
    }
}

// Each pair's quotient as YawRange forms it, (hi - lo) + s c over d; the
// range is the least quotient over d > 0 down to the largest over d < 0 (a
// NaN quotient ignored, as std::min and std::max ignore it there), which do
// not depend on the order the pairs come in.
bool YawPairs::Empty(double s) const {
  for (int n = 0; n < levels_; ++n)
    if (width_ + s * level_[n] < 0.0) return true;
  double hi = 1.0, lo = 0.0;
  for (int n = 0; n < uppers_; ++n) hi = std::min(hi, (width_ + s * upper_[n].c) / upper_[n].d);
  for (int n = 0; n < lowers_; ++n) lo = std::max(lo, (width_ + s * lower_[n].c) / lower_[n].d);
  return lo > hi;
}

namespace {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SERA_ALLOCATION_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define SERA_ALLOCATION_CLONES
#endif

typedef double Fractions8 __attribute__((vector_size(64)));
typedef long long Decisions8 __attribute__((vector_size(64)));

// YawPairs::Empty at the eight fractions s[0..7] at once (one per vector
// element): the same operations as Empty per element (no contraction in this
// file), the quotients' least and largest kept as std::min and std::max keep
// them (a NaN quotient ignored); empty[l] = -1 where s[l] is empty, else 0.
SERA_ALLOCATION_CLONES void EmptyAt(const double* s8, double width, const double* level, int levels,
                                    const double* upper_d, const double* upper_c, int uppers, const double* lower_d,
                                    const double* lower_c, int lowers, long long* empty8) {
  Fractions8 s;
  std::memcpy(&s, s8, sizeof s);
  Decisions8 empty = {};
  for (int n = 0; n < levels; ++n) empty |= (Decisions8)((width + s * level[n]) < 0.0);
  const Fractions8 zero = {};
  Fractions8 hi = zero + 1.0, lo = zero;  // as Empty starts
  for (int n = 0; n < uppers; ++n) {
    const Fractions8 q = (width + s * upper_c[n]) / upper_d[n];
    hi = q < hi ? q : hi;  // std::min(hi, q)
  }
  for (int n = 0; n < lowers; ++n) {
    const Fractions8 q = (width + s * lower_c[n]) / lower_d[n];
    lo = lo < q ? q : lo;  // std::max(lo, q)
  }
  empty |= (Decisions8)(lo > hi);
  std::memcpy(empty8, &empty, sizeof empty);
}

}  // namespace

double YawPairs::LargestFeasible() const {
  double upper_d[12], upper_c[12], lower_d[12], lower_c[12];
  for (int n = 0; n < uppers_; ++n) upper_d[n] = upper_[n].d, upper_c[n] = upper_[n].c;
  for (int n = 0; n < lowers_; ++n) lower_d[n] = lower_[n].d, lower_c[n] = lower_[n].c;
  double feasible = 0.0, infeasible = 1.0;
  int halvings = 0;
  for (;;) {
    // The next three halvings' midpoints as a heap: node k halves [lo_k,
    // hi_k]; node 2k follows an empty midpoint (hi = mid), 2k + 1 a feasible one.
    double lo[8], hi[8], mid[8];
    long long empty[8];
    lo[1] = feasible, hi[1] = infeasible;
    for (int k = 1; k < 8; ++k) {
      mid[k] = 0.5 * (lo[k] + hi[k]);
      if (k < 4) lo[2 * k] = lo[k], hi[2 * k] = mid[k], lo[2 * k + 1] = mid[k], hi[2 * k + 1] = hi[k];
    }
    mid[0] = mid[1];  // a spare element
    EmptyAt(mid, width_, level_, levels_, upper_d, upper_c, uppers_, lower_d, lower_c, lowers_, empty);
    for (int level = 0, k = 1; level < 3; ++level) {
      if (halvings == 60 || mid[k] == feasible || mid[k] == infeasible) return feasible;
      ++halvings;
      (empty[k] ? infeasible : feasible) = mid[k];
      k = 2 * k + (empty[k] ? 0 : 1);
    }
  }
}

}  // namespace allocation

namespace {
using allocation::Interval;
using allocation::Parts;
using allocation::YawPairs;
using allocation::YawRange;

// Lowest and highest collective over the yaw fractions in k: L(k) =
// max_i(lo - s a_i - k y_i) is convex and U(k) = min_i(hi - ...) concave,
// both piecewise linear, so their extremes lie at the ends or where two
// rotors' lines cross.
Interval CollectiveRange(const Parts& p, double s, const Interval& k) {
  std::array<double, 8> candidates{};
  int count = 0;
  candidates[count++] = k.lo;
  candidates[count++] = k.hi;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const double d = p.y[i] - p.y[j];
      if (d == 0.0) continue;
      const double c = s * (p.a[j] - p.a[i]) / d;
      if (c > k.lo && c < k.hi && count < static_cast<int>(candidates.size())) candidates[count++] = c;
    }
  Interval t{INFINITY, -INFINITY};
  for (int c = 0; c < count; ++c) {
    const Eigen::Vector4d part = s * p.a + candidates[c] * p.y;
    t.lo = std::min(t.lo, p.lo - part.minCoeff());
    t.hi = std::max(t.hi, p.hi - part.maxCoeff());
  }
  return t;
}

// The largest yaw fraction in k at which collective t and fraction s fit.
double LargestYaw(const Parts& p, double s, double t, const Interval& k) {
  double best = k.hi, least = k.lo;
  for (int i = 0; i < 4; ++i) {
    const double base = t + s * p.a[i];
    if (p.y[i] > 0.0) {
      best = std::min(best, (p.hi - base) / p.y[i]);
      least = std::max(least, (p.lo - base) / p.y[i]);
    } else if (p.y[i] < 0.0) {
      best = std::min(best, (p.lo - base) / p.y[i]);
      least = std::max(least, (p.hi - base) / p.y[i]);
    }
  }
  // Round-off can leave the interval empty by a few ulps; the final clip
  // then keeps the forces in the box.
  return std::max(least, std::min(best, k.hi));
}

}  // namespace

const char* ToString(AllocationMode mode) { return mode == AllocationMode::kPriority ? "priority" : "clip"; }

AllocationMode ParseAllocationMode(const std::string& name, const std::string& field) {
  if (name == "priority") return AllocationMode::kPriority;
  if (name == "clip") return AllocationMode::kClip;
  throw std::invalid_argument(field + ": unknown allocation '" + name + "'; expected priority or clip");
}

void RotorBand::Validate(const std::string& field) const {
  if (!(std::isfinite(min_n) && min_n >= 0.0))
    throw std::invalid_argument(field + ".min_n: expected a finite value >= 0, got " + std::to_string(min_n));
  if (!(std::isfinite(max_n) && max_n > min_n))
    throw std::invalid_argument(field + ".max_n: expected a finite value > min_n (" + std::to_string(min_n) +
                                "), got " + std::to_string(max_n));
}

ControlAllocator::ControlAllocator(const RotorMixing& mixing, const RotorBand& band, AllocationMode mode)
    : mixing_(mixing), band_(band), mode_(mode) {
  band_.Validate("rotor band");
}

Allocation ControlAllocator::Allocate(const Eigen::Vector4d& wrench) const {
  Allocation out;
  out.demanded_forces = mixing_.RotorForces(wrench);
  const bool inside = out.demanded_forces.minCoeff() >= band_.min_n && out.demanded_forces.maxCoeff() <= band_.max_n;
  if (inside) {
    out.forces = out.demanded_forces;
    return out;
  }
  if (mode_ == AllocationMode::kClip) {
    out.forces = RotorMixing::Clip(out.demanded_forces, band_.min_n, band_.max_n);
    out.saturated = true;
    return out;
  }
  return Priority(wrench, out.demanded_forces);
}

Allocation ControlAllocator::Priority(const Eigen::Vector4d& w, const Eigen::Vector4d& demanded) const {
  Parts p;
  p.a = mixing_.RotorForces(Eigen::Vector4d(0.0, w[1], w[2], 0.0));
  p.y = mixing_.RotorForces(Eigen::Vector4d(0.0, 0.0, 0.0, w[3]));
  p.t0 = 0.25 * w[0];
  p.lo = band_.min_n;
  p.hi = band_.max_n;
  // s: bisection on the convex feasible set, which holds s = 0 (k = 0).
  double s = 1.0;
  if (YawRange(p, 1.0).empty()) {
    s = YawPairs(p).LargestFeasible();
  }
  const Interval k_range = YawRange(p, s);
  const Interval t_range = CollectiveRange(p, s, k_range);
  const double t = std::clamp(p.t0, t_range.lo, std::max(t_range.lo, t_range.hi));
  const double k = LargestYaw(p, s, t, k_range);
  Allocation out;
  out.demanded_forces = demanded;
  out.forces = RotorMixing::Clip(Eigen::Vector4d::Constant(t) + s * p.a + k * p.y, p.lo, p.hi);
  out.saturated = true;
  out.roll_pitch_fraction = s;
  out.yaw_fraction = k;
  return out;
}

}  // namespace sera::models
