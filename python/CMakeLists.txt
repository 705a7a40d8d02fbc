# The Python module `sera` (pybind11): bindings over the library functions and
# the Problem/Solver abstraction, no logic of its own. Built into
# build/<preset>/python/, so `PYTHONPATH=build/release/python python3 -c
# "import sera"` works from the source root.

# pybind11, NumPy and pytest are Debian packages, built for Debian's own
# interpreter; another interpreter earlier on PATH (pyenv, a venv) would lack
# them. -DPython_EXECUTABLE=... picks another one.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the sera module and its tests")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

file(GLOB sera_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# NO_EXTRAS: no link-time optimisation (a slow link of every static library
# for nothing measurable); hidden visibility is set by hand below.
pybind11_add_module(sera_python MODULE NO_EXTRAS ${sera_python_sources})
target_link_libraries(sera_python PRIVATE sera_toolbox)
set_target_properties(sera_python PROPERTIES
  OUTPUT_NAME sera
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

if(SERA_BUILD_TESTS)
  # A sanitizer build's module loads into the system Python only with the
  # ASan runtime first in the process, and libstdc++ with it (else ASan's
  # __cxa_throw interceptor finds no real one and aborts at the first C++
  # exception); Python's own allocations at exit are not leaks of ours, so
  # the leak check is off there (every other check on).
  set(sera_python_sanitizer_env "")
  if(SERA_SANITIZER_FLAGS MATCHES "address")
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE sera_libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                    OUTPUT_VARIABLE sera_libstdcxx OUTPUT_STRIP_TRAILING_WHITESPACE)
    set(sera_python_sanitizer_env ";LD_PRELOAD=${sera_libasan} ${sera_libstdcxx};ASAN_OPTIONS=detect_leaks=0")
  endif()
  # One ctest test per pytest file, so that ctest's summary counts them.
  file(GLOB sera_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test_file ${sera_python_tests})
    get_filename_component(name ${test_file} NAME_WE)
    add_test(NAME python.${name}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python.${name} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SERA_BINARY=$<TARGET_FILE:sera>;SERA_SOURCE_DIR=${PROJECT_SOURCE_DIR};SERA_BUILD_DIR=${PROJECT_BINARY_DIR}${sera_python_sanitizer_env}")
  endforeach()
endif()
