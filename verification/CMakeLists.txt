# Analytical reference solutions: pure functions, their own library so that they are tested alone.
file(GLOB _analytic_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/analytic/*.cpp)
if(_analytic_src)
  add_library(ibdem_analytic STATIC ${_analytic_src})
  target_link_libraries(ibdem_analytic PUBLIC GSL::gsl Eigen3::Eigen)
else()
  add_library(ibdem_analytic INTERFACE)
  target_link_libraries(ibdem_analytic INTERFACE GSL::gsl Eigen3::Eigen)
endif()
target_include_directories(ibdem_analytic INTERFACE ${PROJECT_SOURCE_DIR})
if(_analytic_src)
  target_include_directories(ibdem_analytic PUBLIC ${PROJECT_SOURCE_DIR})
endif()

# The harness: run/ (one run of a case), suite/ (benchmarks, checks, report), app/ (the CLI).
file(GLOB _harness_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/run/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/suite/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/suite/checks/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
list(REMOVE_ITEM _harness_src ${CMAKE_CURRENT_SOURCE_DIR}/app/main.cpp)
add_library(ibdem_harness STATIC ${_harness_src})
target_include_directories(ibdem_harness PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ibdem_harness PUBLIC ibdem_coupling ibdem_parallel ibdem_analytic nlohmann_json::nlohmann_json GSL::gsl)

execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} rev-parse --short HEAD
  OUTPUT_VARIABLE _commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
get_directory_property(_opts COMPILE_OPTIONS)
string(JOIN " " _flags ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${CMAKE_BUILD_TYPE}} ${_opts})
target_compile_definitions(ibdem_harness PRIVATE
  IBDEM_VERSION="${PROJECT_VERSION}"
  IBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  IBDEM_PYTHON="${IBDEM_PYTHON}"
  IBDEM_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  IBDEM_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  IBDEM_FLAGS="${_flags}")

add_executable(ibdem app/main.cpp)
target_link_libraries(ibdem PRIVATE ibdem_harness)
