// The inverse dynamics in lanes (and q'' from the terms it kept) in AVX2 (-mavx2), without FMA contraction
// (models/CMakeLists.txt). A translation unit of its own: beside the
// right-hand side's kernel, GCC calls the terms' helpers out of line from
// both, and the right-hand side is about 5 % slower.
#include "sera/models/fixed_link_lanes.h"
#include "sera/models/fixed_link_terms-inl.h"

namespace sera::models::lanes {

void InverseDynamicsLanesAvx2(const AerialManipulatorParameters& parameters, const ArmPoint* points, int num_points,
    const double* q, const double* qd, const double* qdd, double* force, double* euler_sin, double* euler_cos, int lanes,
    int count, double* kept) {
  InverseDynamicsLanesKernel(parameters, points, num_points, q, qd, qdd, force, euler_sin, euler_cos, lanes, count,
                             kept);
}

void AccelerationKeptLanesAvx2(const AerialManipulatorParameters& parameters, const double* kept, const double* w,
    double* qdd, int lanes, int count, const double* external) {
  AccelerationKeptLanesKernel(parameters, kept, w, qdd, lanes, count, external);
}

}  // namespace sera::models::lanes
