# cmake -DSERA_BINARY_DIR=... -DSERA_SOURCE_DIR=... -DWORK_DIR=... [-DGENERATOR=...]
#       [-DCOMPILER_LAUNCHER=...] [-DSANITIZER_FLAGS=...] -P run_consumer.cmake
# Installs the sera build in SERA_BINARY_DIR into WORK_DIR/prefix, configures
# tests/package against that prefix alone, builds it and runs its programs.
# Any failing step fails the test with its output.
foreach(var SERA_BINARY_DIR SERA_SOURCE_DIR WORK_DIR)
  if(NOT ${var})
    message(FATAL_ERROR "run_consumer.cmake: ${var} is not set")
  endif()
endforeach()
set(prefix ${WORK_DIR}/prefix)
set(build ${WORK_DIR}/build)
file(REMOVE_RECURSE ${prefix})

function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  message("${out}")
  if(NOT rc EQUAL 0)
    list(JOIN ARGN " " command)
    message(FATAL_ERROR "failed (${rc}): ${command}")
  endif()
endfunction()

step(${CMAKE_COMMAND} --install ${SERA_BINARY_DIR} --prefix ${prefix})
# The installed headers hold only the sera/ root and the generated version.
file(GLOB roots RELATIVE ${prefix}/include ${prefix}/include/*)
if(NOT roots STREQUAL "sera")
  message(FATAL_ERROR "include/ of the install holds ${roots}, expected only sera")
endif()

# CLI11 belongs to the executable alone, Ceres is private: neither appears in
# an installed header or in the exported targets.
file(GLOB_RECURSE headers ${prefix}/include/sera/*.h)
foreach(header ${headers})
  file(STRINGS ${header} hits REGEX "#include [<\"](CLI/|ceres/)")
  if(hits)
    message(FATAL_ERROR "${header} includes ${hits}")
  endif()
endforeach()
file(GLOB exports ${prefix}/lib*/cmake/sera/*.cmake)
foreach(file ${exports})
  file(STRINGS ${file} hits REGEX "CLI11|${SERA_SOURCE_DIR}/(solvers|models|tuning|learning|toolbox)|${SERA_BINARY_DIR}/include")
  if(hits)
    message(FATAL_ERROR "${file} names CLI11 or the source/build tree: ${hits}")
  endif()
endforeach()

set(configure_args -S ${SERA_SOURCE_DIR}/tests/package -B ${build}
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release -DSERA_SOURCE_DIR=${SERA_SOURCE_DIR}
  -DSERA_BUILD_DIR=${SERA_BINARY_DIR} -DSERA_PREFIX=${prefix})
if(GENERATOR)
  list(APPEND configure_args -G ${GENERATOR})
endif()
if(COMPILER_LAUNCHER)
  list(APPEND configure_args -DCMAKE_CXX_COMPILER_LAUNCHER=${COMPILER_LAUNCHER})
endif()
# A sanitizer build's static libraries need the sanitizer runtime in the
# consumer too (the asan preset).
if(SANITIZER_FLAGS)
  list(APPEND configure_args "-DCMAKE_CXX_FLAGS=${SANITIZER_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${SANITIZER_FLAGS}")
endif()
step(${CMAKE_COMMAND} ${configure_args})
step(${CMAKE_COMMAND} --build ${build} -j 2)
step(${build}/consumer_custom_problem)
step(${build}/consumer_closed_loop)
step(${build}/consumer_example_custom_problem)
step(${build}/consumer_all_headers)
