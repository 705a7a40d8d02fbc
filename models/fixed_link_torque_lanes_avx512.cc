// The inverse dynamics in lanes (and q'' from the terms it kept) in AVX-512F (-mavx512f -mfma), without FMA contraction
// (models/CMakeLists.txt). A translation unit of its own: beside the
// right-hand side's kernel, GCC calls the terms' helpers out of line from
// both, and the right-hand side is about 5 % slower.
#include "sera/models/fixed_link_lanes.h"
#include "sera/models/fixed_link_terms-inl.h"

SERA_DEFINE_TORQUE_LANES(Avx512)
