# Each example is one runnable file; tests run them so that they cannot rot.
file(GLOB example_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
set(example_targets "")
foreach(source ${example_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(example_${name} ${source})
  list(APPEND example_targets example_${name})
  target_link_libraries(example_${name} PRIVATE sera_toolbox)
  target_compile_definitions(example_${name} PRIVATE SERA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# Tests run the examples, so they build them first.
set(SERA_EXAMPLE_TARGETS ${example_targets} PARENT_SCOPE)
