#pragma once
// FixedLinkDynamics' lane kernels, one per instruction set, each in its own
// translation unit compiled with that set's flags (fixed_link_lanes_<isa>.cc),
// and the run-time choice of the widest one this CPU and its OS run. Private
// to models/ (not installed); tests and benches compare the kernels.

#include <vector>

#include "sera/models/fixed_link_dynamics.h"

namespace sera::models::lanes {

/// Lanes [0, count) of `lanes` side by side (count rounded up to whole batches);
/// external: null, or 6 external generalised-force values per lane (see
/// FixedLinkDynamics::Acceleration).
using Kernel = void (*)(const AerialManipulatorParameters& parameters, const ArmPoint* points, int num_points,
                        const double* q, const double* qd, const double* w, double* qdd, int lanes, int count,
                        const double* external);

/// Sines and cosines of n values, in batches.
using SinCos = void (*)(const double* x, double* s, double* c, int n);
/// One state's q'' (FixedLinkDynamics::Acceleration) and inverse dynamics
/// (FixedLinkDynamics::InverseDynamics), scalar code compiled with the set's
/// flags (wider registers for the same IEEE operations, no contraction).
using ScalarAcceleration = void (*)(const AerialManipulatorParameters& parameters, const ArmPoint* points,
                                    int num_points, const double* q, const double* qd, const double* w, double* qdd,
                                    const double* external);
using ScalarInverseDynamics = void (*)(const AerialManipulatorParameters& parameters, const ArmPoint* points,
                                       int num_points, const double* q, const double* qd, const double* qdd,
                                       double* force, FixedLinkDynamics::EulerSinCos* euler);

/// InverseDynamics for lanes [0, count) of `lanes`, in the layout of Kernel;
/// euler_sin, euler_cos: 3 values per lane (the Euler angles' sines and
/// cosines the terms took), or both null; kept: null, or KeptValuesPerLane x
/// lanes values that take each lane's terms of M, C q' and G for
/// AccelerationKeptLanes.
using InverseDynamicsLanes = void (*)(const AerialManipulatorParameters& parameters, const ArmPoint* points,
                                      int num_points, const double* q, const double* qd, const double* qdd,
                                      double* force, double* euler_sin, double* euler_cos, int lanes, int count,
                                      double* kept);
/// Kernel's q'' at the states whose terms InverseDynamicsLanes kept (lanes
/// [0, count)), with inputs w and external (or null): bit-identical to Kernel there.
using AccelerationKeptLanes = void (*)(const AerialManipulatorParameters& parameters, const double* kept,
                                       const double* w, double* qdd, int lanes, int count, const double* external);
/// The values per lane InverseDynamicsLanes keeps for an arm of num_links links.
int KeptValuesPerLane(int num_links);

struct InstructionSet {
  const char* name;  ///< "sse2", "avx2", "avx512f" (xsimd's names)
  int width;         ///< doubles per batch
  Kernel kernel;
  /// The kernel's sine and cosine; the scalar path uses Widest()'s, so that
  /// it rounds as the lanes do whichever set runs.
  SinCos sincos;
  /// The scalar path, Widest()'s: bit-identical in every set (tested).
  ScalarAcceleration acceleration;
  ScalarInverseDynamics inverse_dynamics;
  /// The inverse dynamics in lanes, bit-identical lane by lane to the scalar one.
  InverseDynamicsLanes inverse_dynamics_lanes;
  AccelerationKeptLanes acceleration_kept_lanes;
};

/// Each set's InverseDynamicsLanes and AccelerationKeptLanes (fixed_link_torque_lanes_<isa>.cc).
void InverseDynamicsLanesBaseline(const AerialManipulatorParameters& parameters, const ArmPoint* points, int num_points,
    const double* q, const double* qd, const double* qdd, double* force, double* euler_sin, double* euler_cos, int lanes,
    int count, double* kept);
void AccelerationKeptLanesBaseline(const AerialManipulatorParameters& parameters, const double* kept, const double* w,
    double* qdd, int lanes, int count, const double* external);
void InverseDynamicsLanesAvx2(const AerialManipulatorParameters& parameters, const ArmPoint* points, int num_points,
    const double* q, const double* qd, const double* qdd, double* force, double* euler_sin, double* euler_cos, int lanes,
    int count, double* kept);
void AccelerationKeptLanesAvx2(const AerialManipulatorParameters& parameters, const double* kept, const double* w,
    double* qdd, int lanes, int count, const double* external);
void InverseDynamicsLanesAvx512(const AerialManipulatorParameters& parameters, const ArmPoint* points, int num_points,
    const double* q, const double* qd, const double* qdd, double* force, double* euler_sin, double* euler_cos, int lanes,
    int count, double* kept);
void AccelerationKeptLanesAvx512(const AerialManipulatorParameters& parameters, const double* kept, const double* w,
    double* qdd, int lanes, int count, const double* external);

/// The build's baseline (SSE2 on x86-64, xsimd's default elsewhere).
InstructionSet Baseline();
/// Those this CPU and OS run, narrowest first (the baseline always).
std::vector<InstructionSet> Available();
/// The widest of Available(), chosen once.
const InstructionSet& Widest();
/// The set for the lanes past Widest()'s last whole batch when they fit in
/// one batch of it (at most half of Widest()'s): AVX2 beside AVX-512F, whose
/// one-batch calls cost about 15-30 % less for the right-hand side, the
/// inverse dynamics and q'' from kept terms (bench_throughput --kernels);
/// null elsewhere (SSE2 is no cheaper than AVX2 for the right-hand side).
const InstructionSet* Tail();
/// Calls run(set, first, n) for lanes [0, count) of `lanes` (count <=
/// lanes): Widest() over its whole batches, then the rest in Tail() where
/// it has one and its batch stays within `lanes`, else all in Widest(). A
/// kernel called with pointers moved to `first` and the stride `lanes`
/// then touches lanes [first, first + n) rounded up to its batch.
template <typename Run>
void ByTail(int lanes, int count, Run&& run) {
  const InstructionSet& wide = Widest();
  const InstructionSet* tail = Tail();
  const int rest = count % wide.width, whole = count - rest;
  if (tail == nullptr || rest == 0 || rest > tail->width || whole + tail->width > lanes) return run(wide, 0, count);
  if (whole > 0) run(wide, 0, whole);
  run(*tail, whole, rest);
}

}  // namespace sera::models::lanes
