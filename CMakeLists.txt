cmake_minimum_required(VERSION 3.25)
project(sera VERSION 0.1.0 DESCRIPTION "Robot autonomy as optimization problems" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SERA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SERA_BUILD_BENCH "Build the benchmarks" ON)
option(SERA_BUILD_EXAMPLES "Build the examples" ON)

# Every dependency is a Debian 12 package; `make deps` installs the missing ones.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(SUNDIALS 6.4 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

add_compile_options(-Wall -Wextra -Wpedantic)
# sera parallelises at the level of whole evaluations (OpenMP over a
# generation, over repeated runs); Eigen's own OpenMP GEMM threads would nest
# inside those and spin on small matrices, so they are off.
add_compile_definitions(EIGEN_DONT_PARALLELIZE)
# GCC 12's -Wrestrict fires inside libstdc++'s std::string operator+ at -O3
# (GCC bug 105329), on code that has no overlap at all.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()

# One library per top-level folder; each folder's CMakeLists lists its sources.
add_subdirectory(solvers)
add_subdirectory(models)
add_subdirectory(tuning)
add_subdirectory(learning)
add_subdirectory(toolbox)

if(SERA_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(SERA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SERA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
