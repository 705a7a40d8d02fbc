// The lane kernel at the build's baseline instruction set, and the run-time
// choice among the kernels.
#include "sera/models/fixed_link_lanes.h"

#include <optional>
#include <string>

#include "sera/models/fixed_link_terms-inl.h"

namespace sera::models::lanes {

#if SERA_LANES_X86
InstructionSet Avx2();    // fixed_link_lanes_avx2.cc, compiled with -mavx2
InstructionSet Avx512();  // fixed_link_lanes_avx512.cc, compiled with -mavx512f
#endif

InstructionSet Baseline() {
  return {xsimd::default_arch::name(), static_cast<int>(xsimd::batch<double>::size), &AccelerationLanesKernel,
          &SinCosValues, &AccelerationKernel, &InverseDynamicsKernel, &InverseDynamicsLanesBaseline,
          &AccelerationKeptLanesBaseline};
}

std::vector<InstructionSet> Available() {
  std::vector<InstructionSet> sets{Baseline()};
#if SERA_LANES_X86
  // GCC's and Clang's check includes the OS's support for the wider registers.
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2")) sets.push_back(Avx2());
  if (__builtin_cpu_supports("avx512f")) sets.push_back(Avx512());
#endif
  return sets;
}

int KeptValuesPerLane(int num_links) {
  int values = 0;
  ForLinkCount(num_links, [&](auto n) { values = kKeptPerLane<decltype(n)::value>; });
  return values;
}

const InstructionSet& Widest() {
  static const InstructionSet widest = Available().back();
  return widest;
}

const InstructionSet* Tail() {
  static const std::optional<InstructionSet> tail = []() -> std::optional<InstructionSet> {
    if (std::string(Widest().name) != "avx512f") return std::nullopt;
    for (const InstructionSet& set : Available())
      if (std::string(set.name) == "avx2") return set;
    return std::nullopt;
  }();
  return tail ? &*tail : nullptr;
}

}  // namespace sera::models::lanes
