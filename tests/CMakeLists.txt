# One GoogleTest executable per library folder, mirroring the source tree.
include(GoogleTest)
foreach(folder solvers models tuning learning toolbox)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cc)
  if(NOT test_sources)
    continue()
  endif()
  set(target sera_${folder}_tests)
  # Each test process's temporary files in a folder of its own, removed at its end.
  add_executable(${target} ${test_sources} ${CMAKE_CURRENT_SOURCE_DIR}/common/private_temp_dir.cc)
  target_link_libraries(${target} PRIVATE sera_toolbox GTest::gtest GTest::gtest_main GTest::gmock)
  # Shared fixtures are included as "tests/<folder>/...".
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE
    SERA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SERA_BINARY="$<TARGET_FILE:sera>"
    SERA_EXAMPLES_DIR="${PROJECT_BINARY_DIR}/examples")
  add_dependencies(${target} sera ${SERA_EXAMPLE_TARGETS})
  gtest_discover_tests(${target} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
endforeach()

# The installed package, used by a separate project (tests/package/): install
# into a prefix under the build tree, configure, build, run.
add_test(NAME package_consumer
  COMMAND ${CMAKE_COMMAND} -DSERA_BINARY_DIR=${PROJECT_BINARY_DIR} -DSERA_SOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${PROJECT_BINARY_DIR}/package-test -DGENERATOR=${CMAKE_GENERATOR}
          -DCOMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} "-DSANITIZER_FLAGS=${SERA_SANITIZER_FLAGS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_consumer.cmake)
# It compiles two files; the install copies what the build made.
set_tests_properties(package_consumer PROPERTIES TIMEOUT 900)

# --- sera report in a real browser (issue 27, owned by the report work) ----
# Headless Chromium over the DevTools pipe (tests/browser/, Python's standard
# library only): a small tune's page loads with no console error and no
# request, its front points are pareto.csv's rows, a click on the knee shows
# its gains; the same for a run whose names hold markup, and for analysis and
# validation folders. Skipped (exit 77) with a message when chromium is not
# installed (`make deps` installs it). Screenshots: build/<preset>/browser-artifacts/.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME report_browser
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/report_browser_test.py
            --sera $<TARGET_FILE:sera> --artifacts ${PROJECT_BINARY_DIR}/browser-artifacts)
  set_tests_properties(report_browser PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
# --- end sera report in a real browser ---------------------------------------
