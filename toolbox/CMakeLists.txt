# sera_toolbox: configuration, reports, plots and the commands of the `sera` CLI.
file(GLOB sera_toolbox_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM sera_toolbox_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
add_library(sera_toolbox ${sera_toolbox_sources})
target_include_directories(sera_toolbox PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sera_toolbox PUBLIC sera_tuning yaml-cpp nlohmann_json::nlohmann_json CLI11::CLI11)
if(TARGET sera_learning)
  target_link_libraries(sera_toolbox PUBLIC sera_learning)
endif()
target_compile_definitions(sera_toolbox PUBLIC SERA_VERSION="${PROJECT_VERSION}")

add_executable(sera main.cc)
target_link_libraries(sera PRIVATE sera_toolbox)
# The binary lives at build/<preset>/sera.
set_target_properties(sera PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# --- sera study over MPI (issue 12, owned by the study work) ---------------
# Optional: built when OpenMPI is installed (`make deps` installs it); the
# serial `sera study` never needs MPI. Building `sera` builds it too, so the
# tests that run it find it next to `sera`.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  add_executable(sera-study-mpi study_mpi/study_mpi_main.cc)
  # MPI first: Debian's Ipopt links the sequential MUMPS, whose libraries
  # export stub MPI_Init & co.; the real OpenMPI must come first in the
  # lookup order or MPI_Init would bind to a stub.
  target_link_libraries(sera-study-mpi PRIVATE MPI::MPI_CXX sera_toolbox)
  set_target_properties(sera-study-mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  add_dependencies(sera sera-study-mpi)
endif()
# --- end sera study over MPI ------------------------------------------------
