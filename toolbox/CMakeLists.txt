# sera_toolbox (sera::toolbox): configuration, reports, plots and the library
# functions under the commands. The commands themselves (every file that
# includes CLI11, directly or through commands.h / learn_commands.h) and
# main.cc form the `sera` executable, so the library never links CLI11.
file(GLOB toolbox_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
set(cli_sources "")
foreach(source ${toolbox_sources})
  file(STRINGS ${source} cli_includes REGEX "#include [<\"](CLI/|(sera/)?toolbox/(learn_)?commands\\.h)")
  if(cli_includes)
    list(APPEND cli_sources ${source})
  endif()
endforeach()
list(REMOVE_ITEM toolbox_sources ${cli_sources})

add_library(sera_toolbox ${toolbox_sources})
sera_library(sera_toolbox toolbox)
target_link_libraries(sera_toolbox PUBLIC sera_tuning sera_learning yaml-cpp
  nlohmann_json::nlohmann_json)

add_executable(sera ${cli_sources})
target_link_libraries(sera PRIVATE sera_toolbox CLI11::CLI11)
# The binary lives at build/<preset>/sera.
set_target_properties(sera PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS sera RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
