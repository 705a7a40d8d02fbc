# sera_solvers (sera::solvers): problem/solver abstraction, NSGA-II, NLopt and
# Ipopt adapters, indicators, ODE integrators. Sources are globbed so that each
# concept can live in its own file without every new file touching this list.
file(GLOB sera_solvers_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(sera_solvers ${sera_solvers_sources})
sera_library(sera_solvers solvers)
# Only Eigen appears in the headers; the backends and OpenMP stay private.
target_link_libraries(sera_solvers PUBLIC Eigen3::Eigen
  PRIVATE OpenMP::OpenMP_CXX
          SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
          NLopt::nlopt PkgConfig::IPOPT)
# The one-at-a-time and the lane Runge–Kutta pairs must round alike (lanes are
# bit-identical to the scalar path): no FMA contraction whatever flags a user adds.
set_source_files_properties(embedded_rk_integrator.cc embedded_rk_lanes.cc
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
