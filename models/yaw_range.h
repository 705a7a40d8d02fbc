#pragma once
// The priority allocation's feasibility test (control_allocation.cc), private
// to models/ (not installed); tests compare its two forms.
//
// With f = t + s a_i + k y_i on rotor i and every f in [lo, hi], the yaw
// fractions k in [0, 1] for which some collective t fits the box at
// roll/pitch fraction s are those where, for every pair of rotors i, j,
// (lo - s a_i - k y_i) <= (hi - s a_j - k y_j). YawRange finds them; the
// bisection on s asks only whether they are empty, which YawPairs answers
// from the pairs' terms sorted once by the sign of their yaw difference (no
// branch per pair and fraction), with the same divisions, so it decides
// exactly as YawRange(parts, s).empty().

#include <Eigen/Core>

namespace sera::models::allocation {

// The allocation's parts, per rotor: f = t + s a_i + k y_i must lie in [lo, hi].
struct Parts {
  Eigen::Vector4d a, y;
  double t0, lo, hi;
};

struct Interval {
  double lo = 0.0, hi = 1.0;
  bool empty() const { return lo > hi; }
};

/// The yaw fractions k in [0, 1] that fit at roll/pitch fraction s.
Interval YawRange(const Parts& p, double s);

/// The pairs' terms of YawRange, formed once for a bisection on s.
class YawPairs {
 public:
  explicit YawPairs(const Parts& p);
  /// YawRange(p, s).empty(), bit for bit the same decision: first from
  /// each pair's reciprocal 1 / d (products, not divisions), and where the
  /// range's ends lie within those products' rounding bound of each other
  /// (a bisection's last few steps) from the divisions.
  bool Empty(double s) const;
  /// The same decision from the divisions alone.
  bool EmptyByDivision(double s) const;

 private:
  // Ordered pairs (i, j), i != j: d = y_j - y_i, c = a_i - a_j, r = 1 / d.
  struct Pair {
    double d, c, r;
  };
  Pair upper_[12], lower_[12];  // d > 0 bounds k above, d < 0 below
  double level_[12];            // c of the pairs with d = 0 (or NaN)
  int uppers_ = 0, lowers_ = 0, levels_ = 0;
  bool reciprocals_ = true;  // every |d| within [1e-300, 1e300]
  // A pair with d = 0 empties the range at s; the range from the divisions is empty.
  bool LevelEmpties(double s) const;
  bool DividedEmpty(double s) const;
  double width_;  // hi - lo
};

}  // namespace sera::models::allocation
