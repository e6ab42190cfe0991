# The granflow Python package, built into build/python/granflow/: __init__.py, report.py and
# the compiled _granflow module, against Debian's /usr/bin/python3 (the python3 first on the
# PATH may be another one, without numpy).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
if(Python_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(WARNING "granflow: no Python module: it needs pybind11-dev and python3-dev (scripts/deps)")
  return()
endif()

set(package_dir ${CMAKE_BINARY_DIR}/python/granflow)
file(GLOB module_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(_granflow NO_EXTRAS ${module_srcs})
target_link_libraries(_granflow PRIVATE granflow)
target_compile_definitions(_granflow PRIVATE GRANFLOW_BINARY="${CMAKE_BINARY_DIR}/granflow"
                                             GRANFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(_granflow PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
# granflow.sweep and granflow.calibrate run the executable, as the command line does.
add_dependencies(_granflow granflow_app)

# The package's Python files are copied at build time, so an edit reaches build/python.
file(GLOB package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/granflow/*.py)
set(copied)
foreach(f ${package_files})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${package_dir}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${package_dir}/${name}
                     DEPENDS ${f} VERBATIM)
  list(APPEND copied ${package_dir}/${name})
endforeach()
add_custom_target(granflow_python ALL DEPENDS _granflow ${copied})

# tests/python/test_<name>.py: one CTest test Python.<Name> each, run by the same interpreter.
file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/python/test_*.py)
foreach(t ${python_tests})
  get_filename_component(stem ${t} NAME_WE)
  string(REGEX REPLACE "^test_" "" name ${stem})
  string(REPLACE "_" ";" words ${name})
  set(camel "")
  foreach(w ${words})
    string(SUBSTRING ${w} 0 1 first)
    string(TOUPPER ${first} first)
    string(SUBSTRING ${w} 1 -1 rest)
    string(APPEND camel ${first}${rest})
  endforeach()
  add_test(NAME Python.${camel}
           COMMAND ${Python_EXECUTABLE} -m unittest -v ${stem}
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(Python.${camel} PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GRANFLOW_BINARY=${CMAKE_BINARY_DIR}/granflow;GRANFLOW_SOURCE_DIR=${CMAKE_SOURCE_DIR};OMP_NUM_THREADS=2")
endforeach()
