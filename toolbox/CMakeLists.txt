# sera_toolbox (sera::toolbox): configuration, reports, plots and the library
# functions under the commands. The commands themselves form the `sera`
# executable with main.cc, so the library never links CLI11: a header that
# includes CLI11 is a command header (not installed), and a .cc file that
# includes CLI11 or a command header is a command.
file(GLOB toolbox_headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
file(GLOB toolbox_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
set(cli_headers "")
foreach(header ${toolbox_headers})
  file(STRINGS ${header} cli_includes REGEX "#include <CLI/")
  if(cli_includes)
    get_filename_component(name ${header} NAME)
    list(APPEND cli_headers ${name})
  endif()
endforeach()
list(JOIN cli_headers "|" cli_header_names)
string(REPLACE "." "\\." cli_header_names "${cli_header_names}")
set(cli_sources "")
foreach(source ${toolbox_sources})
  file(STRINGS ${source} cli_includes REGEX "#include [<\"](CLI/|(sera/)?toolbox/(${cli_header_names})\")")
  if(cli_includes)
    list(APPEND cli_sources ${source})
  endif()
endforeach()
list(REMOVE_ITEM toolbox_sources ${cli_sources})

add_library(sera_toolbox ${toolbox_sources})
sera_library(sera_toolbox toolbox PRIVATE_HEADERS ${cli_headers})
target_link_libraries(sera_toolbox PUBLIC sera_tuning sera_learning yaml-cpp
  nlohmann_json::nlohmann_json)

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
  add_executable(sera-study-mpi study_mpi/study_mpi_main.cc)
  # MPI first: Debian's Ipopt links the sequential MUMPS, whose libraries
  # export stub MPI_Init & co.; the real OpenMPI must come first in the
  # lookup order or MPI_Init would bind to a stub.
  target_link_libraries(sera-study-mpi PRIVATE MPI::MPI_CXX sera_toolbox)
  set_target_properties(sera-study-mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  add_dependencies(sera sera-study-mpi)
endif()
# --- end sera study over MPI ------------------------------------------------
