# Benchmarks: each bench program prints JSON. `make bench` runs them one after another.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  # OpenMP: bench_simulation flies its accuracy panel in parallel.
  target_link_libraries(${name} PRIVATE sera_toolbox benchmark::benchmark OpenMP::OpenMP_CXX)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})  # bench/seed_case.h
  target_compile_definitions(${name} PRIVATE SERA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# pagmo2 is only a reference to compare NSGA-II against: it is linked into
# bench_nsga2 alone, never into a sera library.
find_package(pagmo CONFIG QUIET)
if(pagmo_FOUND AND TARGET bench_nsga2)
  target_link_libraries(bench_nsga2 PRIVATE Pagmo::pagmo)
  target_compile_definitions(bench_nsga2 PRIVATE SERA_HAVE_PAGMO=1)
endif()

# bench_mpc times the ceres::Jet linearisation itself.
if(TARGET bench_mpc)
  target_link_libraries(bench_mpc PRIVATE Ceres::ceres)
endif()

# bench_flight's integrator arguments (the file also compiles against the
# speed work's starting point without them; see its header).
if(TARGET bench_flight)
  target_compile_definitions(bench_flight PRIVATE NEW_API=1)
endif()
