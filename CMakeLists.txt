cmake_minimum_required(VERSION 3.25)
project(granflow VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra -Wpedantic)
# No fused multiply-add contraction where a target attribute makes FMA available (the lane
# kernels): their results must be the scalar kernel's, bit for bit.
add_compile_options(-ffp-contract=off)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string concatenation at
  # -O2/-O3 (GCC bug 105651, fixed in GCC 13); our code is not involved.
  add_compile_options(-Wno-restrict)
endif()
option(GRANFLOW_NATIVE "Tune for this machine's CPU (-march=native)" OFF)
if(GRANFLOW_NATIVE)
  add_compile_options(-march=native)
endif()
option(GRANFLOW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(GRANFLOW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
option(GRANFLOW_FUZZ "Build the libFuzzer target fuzz_case_loader (needs clang)" OFF)
if(GRANFLOW_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage for libFuzzer in every library
endif()

# The Python module (python/) links the static libraries into a shared object, so they are
# position-independent; -fno-semantic-interposition keeps GCC inlining within a library as in
# an executable (PIC alone would let each exported function be interposed).
option(GRANFLOW_PYTHON "Build the Python module into build/python/granflow (needs pybind11-dev)" ON)
if(GRANFLOW_PYTHON AND NOT GRANFLOW_SANITIZE)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark QUIET)

# The version, baked into the binary for summary.json and --version; the git commit is
# written at build time (below), so an incremental build after a pull names the new one.
configure_file(src/granflow/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/granflow/core/version.hpp)

# One static library per area, so that an area builds and tests on its own.
# Dependencies point one way: core <- neighbor/geometry <- dem/sph <- cases <- run;
# core <- config, io, analysis <- study <- run.
function(granflow_area name)
  cmake_parse_arguments(A "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/granflow/${name}/*.cpp)
  if(srcs)
    add_library(granflow_${name} STATIC ${srcs})
    target_link_libraries(granflow_${name} PUBLIC ${A_DEPS})
  else()
    add_library(granflow_${name} INTERFACE)
    target_link_libraries(granflow_${name} INTERFACE ${A_DEPS})
  endif()
  if(srcs)
    target_include_directories(granflow_${name} PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)
  else()
    target_include_directories(granflow_${name} INTERFACE ${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)
  endif()
endfunction()

granflow_area(core DEPS OpenMP::OpenMP_CXX fmt::fmt)
set(GRANFLOW_GIT_COMMIT_CPP ${CMAKE_BINARY_DIR}/generated/granflow/core/git_commit.cpp)
add_custom_target(granflow_git_commit
                  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${GRANFLOW_GIT_COMMIT_CPP}
                          -P ${CMAKE_SOURCE_DIR}/cmake/git_commit.cmake
                  BYPRODUCTS ${GRANFLOW_GIT_COMMIT_CPP}
                  COMMENT "" VERBATIM)
target_sources(granflow_core PRIVATE ${GRANFLOW_GIT_COMMIT_CPP})
add_dependencies(granflow_core granflow_git_commit)
granflow_area(neighbor DEPS granflow_core)
granflow_area(geometry DEPS granflow_core)
granflow_area(config DEPS granflow_core tomlplusplus::tomlplusplus)
granflow_area(io DEPS granflow_core nlohmann_json::nlohmann_json)
granflow_area(analysis DEPS granflow_core)
granflow_area(dem DEPS granflow_neighbor granflow_geometry)
# The contact laws pass lane vectors between functions that are all inlined into the lane
# kernels (contact/contact_lanes.hpp): GCC's note that such a call has another ABI without AVX
# does not apply.
target_compile_options(granflow_dem PRIVATE -Wno-psabi)
granflow_area(sph DEPS granflow_neighbor granflow_geometry)
granflow_area(cases DEPS granflow_dem granflow_sph granflow_config granflow_io granflow_analysis)
granflow_area(study DEPS granflow_analysis granflow_io)
# MPI (Open MPI from Debian's libopenmpi-dev): domain decomposition for `mpirun -np N granflow
# run` (docs/parallel.md). Without it the build is the same, on one process.
option(GRANFLOW_MPI "Build with MPI domain decomposition (needs libopenmpi-dev)" ON)
if(GRANFLOW_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
granflow_area(parallel DEPS granflow_dem granflow_cases granflow_io)
if(GRANFLOW_MPI AND MPI_CXX_FOUND)
  target_link_libraries(granflow_parallel PUBLIC MPI::MPI_CXX)
  target_compile_definitions(granflow_parallel PUBLIC GRANFLOW_HAS_MPI=1)
  set(GRANFLOW_HAS_MPI ON)
else()
  target_compile_definitions(granflow_parallel PUBLIC GRANFLOW_HAS_MPI=0)
  if(GRANFLOW_MPI)
    message(STATUS "granflow: MPI not found (libopenmpi-dev): building without domain decomposition")
  else()
    message(STATUS "granflow: GRANFLOW_MPI=OFF: building without domain decomposition")
  endif()
endif()
granflow_area(run DEPS granflow_cases granflow_study granflow_parallel)

add_library(granflow INTERFACE)
target_link_libraries(granflow INTERFACE granflow_run)

add_executable(granflow_app apps/granflow.cpp)
set_target_properties(granflow_app PROPERTIES OUTPUT_NAME granflow
                                              RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(granflow_app PRIVATE granflow CLI11::CLI11)
target_compile_definitions(granflow_app PRIVATE GRANFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The Python module: python/CMakeLists.txt (skipped with a message when pybind11 is missing, and
# in the sanitizer build, whose module an uninstrumented Python could not load).
enable_testing()
if(GRANFLOW_PYTHON AND NOT GRANFLOW_SANITIZE)
  add_subdirectory(python)
endif()

# Tests: each folder tests/<area>/ becomes one GoogleTest executable test_<area>.
enable_testing()
include(GoogleTest)
file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/tests/*)
foreach(dir ${test_dirs})
  if(IS_DIRECTORY ${dir})
    get_filename_component(area ${dir} NAME)
    file(GLOB_RECURSE test_srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(test_srcs)
      add_executable(test_${area} ${test_srcs})
      # An area's tests link that area only, so it builds while other areas are in progress;
      # other folders (cli, regression, cases) link everything and need the executable.
      if(TARGET granflow_${area})
        target_link_libraries(test_${area} PRIVATE granflow_${area} GTest::gtest_main)
      else()
        target_link_libraries(test_${area} PRIVATE granflow GTest::gtest_main)
        add_dependencies(test_${area} granflow_app)
      endif()
      target_compile_definitions(test_${area} PRIVATE
        GRANFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
        GRANFLOW_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data"
        GRANFLOW_BINARY="${CMAKE_BINARY_DIR}/granflow")
      gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
    endif()
  endif()
endforeach()
# The report tests run scripts/report.py, which reads the paper's numbers from the executable.
if(TARGET test_study)
  add_dependencies(test_study granflow_app)
endif()

# The case-loader fuzz target (clang only: libFuzzer), built with -DGRANFLOW_FUZZ=ON.
if(GRANFLOW_FUZZ)
  add_executable(fuzz_case_loader fuzz/case_loader_fuzz.cpp)
  target_compile_options(fuzz_case_loader PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_case_loader PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_case_loader PRIVATE granflow_cases)
endif()

# Benchmarks: each bench/*.cpp is one executable (not tests).
if(benchmark_FOUND)
  file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
  foreach(src ${bench_srcs})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE granflow benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE GRANFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endforeach()
endif()
