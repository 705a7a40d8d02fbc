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
option(SERA_BUILD_PYTHON "Build the Python module (pybind11, NumPy)" ON)
# ccache when it is installed (and no launcher is chosen): a rebuild after a
# pull recompiles only what changed. The release preset (make demo, make
# test) builds in unity batches (CMAKE_UNITY_BUILD): the cost of a fresh
# build is -O3 code for the same Eigen, JSON and gtest templates instantiated
# in every file, which a batch generates once (docs/building.md has the
# measurement). Precompiled headers were measured and dropped: 974 s -> 963 s.
# Symbols in a file's anonymous namespace must therefore not collide with
# another file's of the same library; shared ones live in a header.
find_program(SERA_CCACHE ccache)
if(SERA_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SERA_CCACHE})
endif()
# The -fsanitize= options of a sanitizer build (the asan preset), which the
# package consumer test and the Python tests need to know about.
string(REGEX MATCHALL "-fsanitize=[^ ]+" SERA_SANITIZER_FLAGS "${CMAKE_CXX_FLAGS}")
string(JOIN " " SERA_SANITIZER_FLAGS ${SERA_SANITIZER_FLAGS})

# Static libraries with position-independent code, so that the Python module
# (a shared object) can link them; BUILD_SHARED_LIBS=ON builds shared ones.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Every dependency is a Debian 12 package; `make deps` installs the missing ones.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(SUNDIALS 6.4 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
# Header-only SIMD batches for the right-hand side in lanes (models/, private;
# libxsimd-dev puts them on the default include path). Its CMake target would
# drag xtl into every link line, so only its presence is checked.
find_path(SERA_XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED DOC "xsimd (Debian: libxsimd-dev)")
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

# Headers are included as "sera/<folder>/<file>.h", in the build tree as in the
# install tree: the build tree gets an include root whose sera/<folder> entries
# are links to the source folders, plus the generated sera/version.h.
set(SERA_INCLUDE_ROOT ${PROJECT_BINARY_DIR}/include)
set(SERA_FOLDERS solvers models tuning learning toolbox)
file(MAKE_DIRECTORY ${SERA_INCLUDE_ROOT}/sera)
foreach(folder ${SERA_FOLDERS})
  if(NOT EXISTS ${SERA_INCLUDE_ROOT}/sera/${folder})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${SERA_INCLUDE_ROOT}/sera/${folder} SYMBOLIC)
  endif()
endforeach()
configure_file(scripts/cmake/version.h.in ${SERA_INCLUDE_ROOT}/sera/version.h @ONLY)
install(FILES ${SERA_INCLUDE_ROOT}/sera/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sera)

# sera_library(<target> <folder> [PRIVATE_HEADERS <file>...]): the include
# directories, the exported name sera::<folder> (an alias of the same name in
# the build tree) and the install rules of one folder's library and headers;
# PRIVATE_HEADERS (e.g. the CLI11 command headers) are not installed.
function(sera_library target folder)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "PRIVATE_HEADERS")
  set(exclude "")
  foreach(header ${arg_PRIVATE_HEADERS})
    list(APPEND exclude PATTERN ${header} EXCLUDE)
  endforeach()
  add_library(sera::${folder} ALIAS ${target})
  # The headers are C++20: a consumer that links the target compiles as C++20
  # (its own default may be C++17) without a line of its own.
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${SERA_INCLUDE_ROOT}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${folder})
  install(TARGETS ${target} EXPORT seraTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${folder}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sera/${folder}
    FILES_MATCHING PATTERN "*.h" ${exclude})
endfunction()

# One library per top-level folder; each folder's CMakeLists lists its sources.
add_subdirectory(solvers)
add_subdirectory(models)
add_subdirectory(tuning)
add_subdirectory(learning)
add_subdirectory(toolbox)

# sera::sera: every library at once.
add_library(sera_all INTERFACE)
add_library(sera::sera ALIAS sera_all)
set_target_properties(sera_all PROPERTIES EXPORT_NAME sera)
target_link_libraries(sera_all INTERFACE sera_solvers sera_models sera_tuning sera_learning sera_toolbox)
install(TARGETS sera_all EXPORT seraTargets)

set(SERA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sera)
install(EXPORT seraTargets NAMESPACE sera:: DESTINATION ${SERA_CMAKE_DIR})
configure_package_config_file(scripts/cmake/seraConfig.cmake.in ${PROJECT_BINARY_DIR}/seraConfig.cmake
  INSTALL_DESTINATION ${SERA_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/seraConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/seraConfig.cmake ${PROJECT_BINARY_DIR}/seraConfigVersion.cmake
  DESTINATION ${SERA_CMAKE_DIR})

if(SERA_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(SERA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SERA_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(SERA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
