# sera_solvers: problem/solver abstraction, NSGA-II, indicators, ODE integrators.
# Sources are globbed so that each concept can live in its own file without
# every new file touching this list.
file(GLOB sera_solvers_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(sera_solvers ${sera_solvers_sources})
target_include_directories(sera_solvers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sera_solvers PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
          NLopt::nlopt PkgConfig::IPOPT)
