// The lane kernel in AVX-512F (8 doubles per batch); compiled with -mavx512f
// -mfma (Eigen refuses AVX-512 without FMA) and
// -ffp-contract=off (models/CMakeLists.txt), called only where the CPU runs it.
#include "sera/models/fixed_link_lanes.h"
#include "sera/models/fixed_link_terms-inl.h"

namespace sera::models::lanes {

InstructionSet Avx512() {
  return {xsimd::default_arch::name(), static_cast<int>(xsimd::batch<double>::size), &AccelerationLanesKernel,
          &SinCosValues, &AccelerationKernel, &InverseDynamicsKernel, &InverseDynamicsLanesAvx512,
          &AccelerationKeptLanesAvx512};
}

}  // namespace sera::models::lanes
