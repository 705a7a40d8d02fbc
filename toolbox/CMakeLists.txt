# toolbox/ in layers, each a library of its own, so that an include against
# the flow (a lower layer calling up) fails to link:
#   cli (the `sera` executable)  ->  report  ->  jobs, study  ->  config  ->  io
# io: file formats (CSV, YAML fields, gnuplot, checkpoints, run folders,
# reports); config: the simulation and tuning configuration; jobs: the
# library functions under the commands (tune, compare, select, learn tasks);
# study: batch studies over jobs. cli parses, calls and prints; it is the only
# layer that links CLI11, and its headers are not installed.
#
# sera_toolbox (sera::toolbox) is every library layer at once.
function(sera_toolbox_layer layer)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cc)
  set(target sera_toolbox_${layer})
  add_library(${target} ${sources})
  add_library(sera::toolbox_${layer} ALIAS ${target})
  target_compile_features(${target} PUBLIC cxx_std_20)  # as sera_library's: C++20 headers
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${SERA_INCLUDE_ROOT}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(${target} PROPERTIES EXPORT_NAME toolbox_${layer})
  install(TARGETS ${target} EXPORT seraTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

sera_toolbox_layer(io)
target_link_libraries(sera_toolbox_io PUBLIC sera_tuning sera_learning yaml-cpp nlohmann_json::nlohmann_json)
sera_toolbox_layer(config)
target_link_libraries(sera_toolbox_config PUBLIC sera_toolbox_io)
# The embedded default configuration, compiled in from its YAML file.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/config/default_config.yaml SERA_DEFAULT_CONFIG_YAML)
configure_file(config/default_config_text.cc.in ${CMAKE_CURRENT_BINARY_DIR}/default_config_text.cc @ONLY)
target_sources(sera_toolbox_config PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/default_config_text.cc)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS config/default_config.yaml)
sera_toolbox_layer(jobs)
# compare_mpc.cc is compiled on its own so that adding it leaves the unity
# batches of the other jobs as they were (see compare_methods.cc's note).
set_source_files_properties(jobs/compare_mpc.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# OpenMP (private) for the cases of a reflect study run in parallel.
target_link_libraries(sera_toolbox_jobs PUBLIC sera_toolbox_config PRIVATE OpenMP::OpenMP_CXX)
sera_toolbox_layer(study)
target_link_libraries(sera_toolbox_study PUBLIC sera_toolbox_jobs)
# report: `sera report`'s self-contained HTML pages of run folders, on top of
# jobs and study; its script and styles (report.js, report.css) are compiled in.
sera_toolbox_layer(report)
target_link_libraries(sera_toolbox_report PUBLIC sera_toolbox_study PRIVATE OpenMP::OpenMP_CXX)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/report/report.js SERA_REPORT_JS)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/report/report.css SERA_REPORT_CSS)
configure_file(report/report_assets.cc.in ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cc @ONLY)
target_sources(sera_toolbox_report PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cc)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS report/report.js report/report.css)

add_library(sera_toolbox INTERFACE)
add_library(sera::toolbox ALIAS sera_toolbox)
set_target_properties(sera_toolbox PROPERTIES EXPORT_NAME toolbox)
target_link_libraries(sera_toolbox INTERFACE sera_toolbox_io sera_toolbox_config sera_toolbox_jobs sera_toolbox_study
  sera_toolbox_report)
install(TARGETS sera_toolbox EXPORT seraTargets)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sera/toolbox
  FILES_MATCHING PATTERN "*.h" PATTERN cli EXCLUDE)

# The commands: the `sera` executable (cli/), the only code that links CLI11.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
add_executable(sera ${cli_sources})
target_link_libraries(sera PRIVATE sera_toolbox CLI11::CLI11)
# The binary lives at build/<preset>/sera.
set_target_properties(sera PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS sera RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# --- sera study over MPI (issue 12, owned by the study work) ---------------
# Optional: built when OpenMPI is installed (`make deps` installs it); the
# serial `sera study` never needs MPI. Building `sera` builds it too, so the
# tests that run it find it next to `sera`.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  add_executable(sera-study-mpi cli/study_mpi/study_mpi_main.cc cli/study_options.cc cli/cli_checks.cc)
  # MPI first: Debian's Ipopt links the sequential MUMPS, whose libraries
  # export stub MPI_Init & co.; the real OpenMPI must come first in the
  # lookup order or MPI_Init would bind to a stub.
  target_link_libraries(sera-study-mpi PRIVATE MPI::MPI_CXX sera_toolbox CLI11::CLI11)
  set_target_properties(sera-study-mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  add_dependencies(sera sera-study-mpi)
endif()
# --- end sera study over MPI ------------------------------------------------
