# Each example is one runnable file; tests run them so that they cannot rot.
file(GLOB example_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
foreach(source ${example_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(example_${name} ${source})
  target_link_libraries(example_${name} PRIVATE sera_toolbox)
  target_compile_definitions(example_${name} PRIVATE SERA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
