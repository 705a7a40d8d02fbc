# sera_models (sera::models): pure models (aerial manipulator dynamics, mazes,
# block stacking). The dynamics are templated on the scalar; a user who
# instantiates them with ceres::Jet links Ceres there.
file(GLOB sera_models_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# The right-hand side's lane kernels: one translation unit per x86
# instruction set, chosen at run time (fixed_link_lanes.h); elsewhere only the
# baseline one.
set(sera_lanes_x86 0)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(sera_lanes_x86 1)
else()
  list(REMOVE_ITEM sera_models_sources ${CMAKE_CURRENT_SOURCE_DIR}/fixed_link_lanes_avx2.cc
       ${CMAKE_CURRENT_SOURCE_DIR}/fixed_link_lanes_avx512.cc ${CMAKE_CURRENT_SOURCE_DIR}/fixed_link_torque_lanes_avx2.cc
       ${CMAKE_CURRENT_SOURCE_DIR}/fixed_link_torque_lanes_avx512.cc)
endif()
add_library(sera_models ${sera_models_sources})
sera_library(sera_models models PRIVATE_HEADERS fixed_link_terms-inl.h fixed_link_lanes.h yaw_range.h)
target_link_libraries(sera_models PUBLIC Eigen3::Eigen)
# xsimd (header-only, default include path) is used by the right-hand side's
# translation units only: not part of the installed interface.
target_compile_definitions(sera_models PRIVATE SERA_LANES_X86=${sera_lanes_x86})
# No FMA contraction anywhere in the right-hand side, so that every lane is
# bit-identical to the scalar path whatever flags a user adds. The lane
# kernels start on 64-byte boundaries: where they start changed the pool's
# speed by 5 % between builds that differed elsewhere (docs/speed.md).
# The allocation's feasibility test has a second form beside YawRange
# (yaw_range.h) that must decide alike whatever flags a user adds.
set_source_files_properties(fixed_link_dynamics.cc control_allocation.cc PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
set_source_files_properties(fixed_link_lanes_baseline.cc fixed_link_torque_lanes_baseline.cc PROPERTIES COMPILE_OPTIONS
  "-ffp-contract=off;-falign-functions=64")
if(sera_lanes_x86)
  set_source_files_properties(fixed_link_lanes_avx2.cc fixed_link_torque_lanes_avx2.cc
    PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off;-falign-functions=64")
  # GCC 12 warns inside its own AVX-512 intrinsics (_mm512_undefined_pd).
  set_source_files_properties(fixed_link_lanes_avx512.cc fixed_link_torque_lanes_avx512.cc PROPERTIES COMPILE_OPTIONS
    "-mavx512f;-mfma;-ffp-contract=off;-falign-functions=64;-Wno-uninitialized;-Wno-maybe-uninitialized")
endif()
