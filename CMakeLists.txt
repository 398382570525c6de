cmake_minimum_required(VERSION 3.25)
project(ibdem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(IBDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IBDEM_NATIVE "Optimise for the building machine (-march=native)" ON)
option(IBDEM_BUILD_PERF "Build the Google Benchmark kernel benchmarks" ON)
# libFuzzer target of the case loader (tests/fuzz, target ibdem_fuzz_case); needs clang, e.g.
# -DCMAKE_CXX_COMPILER=clang++-14. Everything is instrumented for coverage, ASan and UBSan.
option(IBDEM_FUZZ "Build the libFuzzer target (clang only)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(IBDEM_NATIVE AND NOT IBDEM_SANITIZE)
  add_compile_options(-march=native)
endif()
if(IBDEM_SANITIZE)
  # UBSan without its vptr check (dynamic type of polymorphic calls): the check instruments every
  # member access through a class with virtual functions, which makes the JSON-heavy translation
  # units compile about a third slower, and the code has few such classes (the run loop's
  # Simulation and Observer), whose lifetime ASan watches anyway.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(IBDEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "IBDEM_FUZZ needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GSL REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(GTest REQUIRED)
# One run on many processes (solver/parallel): Open MPI from the distribution. Without it ibdem
# builds as before and a run is one process; the mpi test label is then empty.
option(IBDEM_MPI "Build with MPI (one run on many processes, solver/parallel)" ON)
if(IBDEM_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    message(STATUS "MPI ${MPI_CXX_VERSION} found: one run on many processes")
  else()
    message(WARNING "IBDEM_MPI is on but no MPI was found (libopenmpi-dev): building for one process")
  endif()
endif()
if(IBDEM_BUILD_PERF)
  find_package(benchmark REQUIRED)
endif()

# The figure script needs an interpreter that has matplotlib; the first python3 on PATH may not.
set(IBDEM_PYTHON "" CACHE FILEPATH "Python interpreter with matplotlib for the report figures")
if(NOT IBDEM_PYTHON)
  foreach(candidate /usr/bin/python3 python3)
    find_program(_py NAMES ${candidate} NO_CACHE)
    if(_py)
      execute_process(COMMAND ${_py} -c "import matplotlib" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
      if(_rc EQUAL 0)
        set(IBDEM_PYTHON ${_py} CACHE FILEPATH "Python interpreter with matplotlib" FORCE)
        break()
      endif()
    endif()
    unset(_py)
  endforeach()
endif()
if(IBDEM_PYTHON)
  message(STATUS "Report figures drawn with ${IBDEM_PYTHON}")
else()
  message(WARNING "No Python interpreter with matplotlib found: reports will have no figures")
endif()

add_subdirectory(solver)
add_subdirectory(verification)

enable_testing()
add_subdirectory(tests)
