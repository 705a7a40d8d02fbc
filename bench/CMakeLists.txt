# Benchmarks: each bench program prints JSON. `make bench` runs them one after another.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE sera_toolbox benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE SERA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
