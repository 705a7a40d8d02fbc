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
