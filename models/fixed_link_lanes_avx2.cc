// The lane kernel in AVX2 (4 doubles per batch); compiled with -mavx2 and
// -ffp-contract=off (models/CMakeLists.txt), called only where the CPU runs it.
#include "sera/models/fixed_link_lanes.h"
#include "sera/models/fixed_link_terms-inl.h"

namespace sera::models::lanes {

InstructionSet Avx2() {
  return {xsimd::default_arch::name(), static_cast<int>(xsimd::batch<double>::size), &AccelerationLanesKernel,
          &SinCosValues, &AccelerationKernel, &InverseDynamicsKernel, &InverseDynamicsLanesAvx2,
          &AccelerationKeptLanesAvx2};
}

}  // namespace sera::models::lanes
