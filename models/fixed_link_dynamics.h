#pragma once
// q'' of the aerial manipulator with the arm's link count fixed at compile
// time: the same equations as AerialManipulator<double>::Acceleration
// (aerial_manipulator-inl.h: quasi-velocity assembly, exact C q' and G),
// written for the arm's structure: every joint turns about body y, so the
// arm's points and Jacobian columns lie in the body x-z plane, and M's
// translational block is m_total I, so q'' comes from a (3 + n) Cholesky of
// its Schur complement instead of a (6 + n) one. Each sine and cosine is
// taken once. This is the closed loop's right-hand side, evaluated 10^4 times
// per flight, and the computed-torque controller's inverse dynamics. Links
// 1..6 are instantiated; both equal the generic path to round-off (tested).
//
//   FixedLinkDynamics dynamics(AerialManipulatorParameters::Seed());
//   dynamics.Acceleration(q.data(), qd.data(), w.data(), qdd.data());

#include <array>
#include <span>

#include "sera/models/aerial_manipulator_parameters.h"

namespace sera::models {

/// A point mass of the arm at r = sum_j coefficients[j] u(s_j), j = 0..last_link
/// (a link's centre of gravity or the payload), as FixedLinkDynamics stores it.
struct ArmPoint {
  int last_link = 0;
  std::array<double, kMaxLinks> coefficients{};
  double mass = 0.0;
};

class FixedLinkDynamics {
 public:
  /// Validates the parameters (throws std::invalid_argument naming the field).
  explicit FixedLinkDynamics(const AerialManipulatorParameters& parameters);

  int num_links() const { return num_links_; }
  /// qdd = M^-1 (B w - C q' - G). q, qd, qdd: 6 + n values; w: 4 + n (N, N m).
  void Acceleration(const double* q, const double* qd, const double* w, double* qdd) const;
  /// The same with an external generalised force on the body (a disturbance):
  /// qdd = M^-1 (B w - C q' - G + [F; Q^T tau; 0]), external = [F, tau] (6
  /// values): F a world-frame force (N) on the position coordinates, tau a
  /// body-frame torque (N m), mapped to the Euler coordinates by Q^T, the
  /// transpose of the angular-rate map omega_body = Q(Omega) Omega'. Null:
  /// exactly Acceleration above.
  void Acceleration(const double* q, const double* qd, const double* w, double* qdd, const double* external) const;
  /// The same for `lanes` states side by side, value i of lane l at
  /// [i * lanes + l] in each array: SIMD batches (xsimd) of the widest
  /// instruction set this CPU runs (LaneInstructionSet()) through the same
  /// arithmetic, so every lane is bit-identical to Acceleration, and a lane
  /// with non-finite input leaves the others untouched.
  void AccelerationLanes(const double* q, const double* qd, const double* w, double* qdd, int lanes) const;
  /// The same for lanes [0, count) of `lanes` only (the layout's stride is
  /// still `lanes`), rounded up to whole batches; the rest of qdd is left as
  /// it is. Lanes past the last whole batch of LaneInstructionSet() may go
  /// through a narrower set's batch (AVX2 beside AVX-512F, where it fits
  /// within `lanes`): one lane costs less there, and every set gives the
  /// same bits.
  void AccelerationLanes(const double* q, const double* qd, const double* w, double* qdd, int lanes, int count) const;
  /// The same with external generalised forces (null: none), 6 values per
  /// lane in the same layout, bit-identical lane by lane to the scalar
  /// Acceleration with external.
  void AccelerationLanes(const double* q, const double* qd, const double* w, double* qdd, int lanes, int count,
                         const double* external) const;
  /// "avx512f", "avx2" or the build's baseline (xsimd's name, "sse2" on x86-64).
  static const char* LaneInstructionSet();
  /// Doubles per SIMD batch of LaneInstructionSet() (8, 4, 2): lane counts
  /// that are multiples of it use no scalar remainder.
  static int LaneWidth();
  /// force = M q'' + C q' + G (the generalised forces that give q''), 6 + n values.
  void InverseDynamics(const double* q, const double* qd, const double* qdd, double* force) const;
  /// The sines and cosines of the Euler angles (phi, theta, psi) the inverse
  /// dynamics took, for a caller that needs them too (the computed-torque
  /// controller): taken once, and rounded as the model rounds them.
  struct EulerSinCos {
    double sin[3], cos[3];
  };
  void InverseDynamics(const double* q, const double* qd, const double* qdd, double* force,
                       EulerSinCos* euler) const;
  /// InverseDynamics for `lanes` states side by side (the layout of
  /// AccelerationLanes), lanes [0, count) only, rounded up to whole batches:
  /// bit-identical lane by lane to InverseDynamics (its last lanes may go
  /// through a narrower set, as AccelerationLanes'). euler_sin and euler_cos
  /// (3 values per lane in the same layout) take the Euler angles' sines and
  /// cosines, or are both null.
  void InverseDynamicsLanes(const double* q, const double* qd, const double* qdd, double* force, double* euler_sin,
                            double* euler_cos, int lanes, int count) const;
  /// The same, keeping each lane's terms of M, C q' and G at its (q, q') in
  /// `kept` (KeptValuesPerLane() x lanes values): AccelerationFromKept then
  /// gives q'' at those states for any input without forming them again
  /// (the computed-torque controller's state is the plant's when it
  /// measures exactly, so its inverse dynamics and the plant's f(x) at the
  /// sample share them).
  void InverseDynamicsLanes(const double* q, const double* qd, const double* qdd, double* force, double* euler_sin,
                            double* euler_cos, int lanes, int count, double* kept) const;
  /// AccelerationLanes(q, qd, w, qdd, lanes, count, external) at the (q, q')
  /// of the lanes whose terms InverseDynamicsLanes kept, bit-identical to it
  /// lane by lane.
  void AccelerationFromKept(const double* kept, const double* w, double* qdd, int lanes, int count,
                            const double* external) const;
  /// The values per lane that InverseDynamicsLanes keeps.
  int KeptValuesPerLane() const;
  /// Whether `other` computes exactly what this does: the same parameters,
  /// compared value for value (so both give the same bits).
  bool SameModel(const FixedLinkDynamics& other) const;
  const AerialManipulatorParameters& parameters() const { return parameters_; }
  /// The arm's point masses (link CoGs, then the payload if any).
  std::span<const ArmPoint> points() const { return {points_.data(), static_cast<size_t>(num_points_)}; }

 private:
  AerialManipulatorParameters parameters_;
  int num_links_;
  std::array<ArmPoint, kMaxLinks + 1> points_;  // link CoGs, then the payload if any
  int num_points_ = 0;
};

}  // namespace sera::models
