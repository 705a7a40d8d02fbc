# A project that uses an installed sera the way a user's would:
#   cmake -S tests/package -B /tmp/consumer -DCMAKE_PREFIX_PATH=<install prefix>
# The `package_consumer` test (tests/CMakeLists.txt) installs the build into a
# prefix under the build tree, configures this project against it, builds and
# runs both programs.
cmake_minimum_required(VERSION 3.25)
project(sera_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(sera 0.1 REQUIRED)
foreach(target solvers models tuning learning toolbox sera)
  if(NOT TARGET sera::${target})
    message(FATAL_ERROR "find_package(sera) did not define sera::${target}")
  endif()
endforeach()

# A user-defined problem solved by NSGA-II: the solvers library alone.
add_executable(consumer_custom_problem custom_problem.cc)
target_link_libraries(consumer_custom_problem PRIVATE sera::solvers)

# A closed-loop flight of the aerial manipulator: the tuning library (and,
# through it, models and solvers).
add_executable(consumer_closed_loop closed_loop.cc)
target_link_libraries(consumer_closed_loop PRIVATE sera::tuning)

# examples/custom_problem.cc as a user would build it, once it includes
# "sera/..." (the source tree is moving to the installed include layout).
if(SERA_SOURCE_DIR)
  set(example ${SERA_SOURCE_DIR}/examples/custom_problem.cc)
  file(STRINGS ${example} legacy_includes REGEX "#include \"(solvers|models|tuning|learning|toolbox)/")
  if(legacy_includes)
    message(STATUS "examples/custom_problem.cc still includes without the sera/ prefix; not built")
  else()
    add_executable(consumer_example_custom_problem ${example})
    target_link_libraries(consumer_example_custom_problem PRIVATE sera::solvers)
  endif()
endif()
