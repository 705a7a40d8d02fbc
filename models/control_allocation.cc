#include "sera/models/control_allocation.h"

#include <algorithm>
#include <array>
#include <cmath>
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
        upper_[uppers_++] = {d, c, 1.0 / d};
      } else if (d < 0.0) {
        lower_[lowers_++] = {d, c, 1.0 / d};
      } else {
        level_[levels_++] = c;  // d = 0 (or NaN): YawRange's last branch
      }
      if (d != 0.0 && !(std::abs(d) >= 1e-300 && std::abs(d) <= 1e300)) reciprocals_ = false;
    }
}

// Each pair's quotient as YawRange forms it, (hi - lo) + s c over d; the
// range is the least quotient over d > 0 down to the largest over d < 0 (a
// NaN quotient ignored, as std::min and std::max ignore it there), which do
// not depend on the order the pairs come in.
//
// With the reciprocals, a quotient q' = fl((width + s c) r) and YawRange's q
// = fl((width + s c) / d) differ by at most 3 roundings, |q' - q| <= 3.4e-16
// |q| (r normal: |d| within [1e-300, 1e300]); so the least of them (and the
// largest) moves by at most that much of itself, and clamped to [.., 1]
// (to [0, ..]) by at most 1e-15 of the larger of 1 and its value. Ends that
// differ by more than both bounds decide as YawRange's would. A NaN quotient
// is NaN both ways (ignored both ways); an infinite end makes the bound
// infinite (the divisions decide).
bool YawPairs::Empty(double s) const {
  if (LevelEmpties(s)) return true;
  if (reciprocals_) {
    double hi = 1.0, lo = 0.0;
    for (int n = 0; n < uppers_; ++n) hi = std::min(hi, (width_ + s * upper_[n].c) * upper_[n].r);
    for (int n = 0; n < lowers_; ++n) lo = std::max(lo, (width_ + s * lower_[n].c) * lower_[n].r);
    const double bound = 1e-15 * (std::max(1.0, std::abs(hi)) + std::max(1.0, std::abs(lo)));
    // Decided as lo > hi unless within the bound (rare: no branch on the answer itself).
    if (std::abs(lo - hi) > bound) return lo > hi;
  }
  return DividedEmpty(s);
}

bool YawPairs::EmptyByDivision(double s) const { return LevelEmpties(s) || DividedEmpty(s); }

bool YawPairs::LevelEmpties(double s) const {
  for (int n = 0; n < levels_; ++n)
    if (width_ + s * level_[n] < 0.0) return true;
  return false;
}

bool YawPairs::DividedEmpty(double s) const {
  double hi = 1.0, lo = 0.0;
  for (int n = 0; n < uppers_; ++n) hi = std::min(hi, (width_ + s * upper_[n].c) / upper_[n].d);
  for (int n = 0; n < lowers_; ++n) lo = std::max(lo, (width_ + s * lower_[n].c) / lower_[n].d);
  return lo > hi;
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
    const YawPairs pairs(p);
    double feasible = 0.0, infeasible = 1.0;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (feasible + infeasible);
      // Adjacent doubles: every iteration left would find mid again.
      if (mid == feasible || mid == infeasible) break;
      // Selected, not branched on: the answer is as likely either way.
      const bool empty = pairs.Empty(mid);
      infeasible = empty ? mid : infeasible;
      feasible = empty ? feasible : mid;
    }
    s = feasible;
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
