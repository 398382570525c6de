include(GoogleTest)

# One GoogleTest binary per module, mirroring solver/ and verification/ (label `unit`).
function(ibdem_unit_tests module dir)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  if(NOT _src)
    return()
  endif()
  add_executable(ibdem_test_${module} ${_src})
  target_link_libraries(ibdem_test_${module} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(ibdem_test_${module} PRIVATE
    IBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" IBDEM_EXECUTABLE="$<TARGET_FILE:ibdem>")
  gtest_discover_tests(ibdem_test_${module}
    TEST_PREFIX "${module}."
    PROPERTIES LABELS unit ENVIRONMENT "OMP_NUM_THREADS=1"
    DISCOVERY_MODE PRE_TEST)
endfunction()

ibdem_unit_tests(core core ibdem_core)
ibdem_unit_tests(lbm lbm ibdem_lbm ibdem_analytic)
ibdem_unit_tests(ib ib ibdem_ib)
ibdem_unit_tests(dem dem ibdem_dem)
ibdem_unit_tests(coupling coupling ibdem_coupling)
ibdem_unit_tests(analytic verification/analytic ibdem_analytic)
ibdem_unit_tests(verification verification ibdem_harness)
if(TARGET ibdem_test_verification)
  add_dependencies(ibdem_test_verification ibdem)  # its command-line tests run the executable
endif()

# Fuzzing of the case loader (tests/fuzz): the replay of the corpus and of every input that ever
# crashed is an ordinary test of every build; the libFuzzer target only with IBDEM_FUZZ (clang).
add_executable(ibdem_fuzz_replay fuzz/case_fuzz.cpp fuzz/replay_main.cpp)
target_link_libraries(ibdem_fuzz_replay PRIVATE ibdem_harness)
add_test(NAME fuzz.replay COMMAND ibdem_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus
                                                    ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/crashes)
set_tests_properties(fuzz.replay PROPERTIES LABELS unit)
if(IBDEM_FUZZ)
  add_executable(ibdem_fuzz_case fuzz/case_fuzz.cpp)
  target_link_libraries(ibdem_fuzz_case PRIVATE ibdem_harness)
  target_compile_options(ibdem_fuzz_case PRIVATE -fsanitize=fuzzer)
  target_link_options(ibdem_fuzz_case PRIVATE -fsanitize=fuzzer)
endif()

# Style: no function longer than 80 lines in solver/ and verification/ (tests/style, Universal
# Ctags); the fixture tests show that the check fails, and how, on an 81-line function.
if(IBDEM_PYTHON)
  set(_style_python ${IBDEM_PYTHON})
else()
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  set(_style_python ${Python3_EXECUTABLE})
endif()
set(_function_length ${_style_python} ${CMAKE_CURRENT_SOURCE_DIR}/style/function_length.py)
add_test(NAME style.function_length COMMAND ${_function_length} --root ${PROJECT_SOURCE_DIR})
add_test(NAME style.function_length.fixture_fails
  COMMAND ${_function_length} --root ${CMAKE_CURRENT_SOURCE_DIR}/style/fixtures .)
add_test(NAME style.function_length.fixture_offender
  COMMAND ${_function_length} --root ${CMAKE_CURRENT_SOURCE_DIR}/style/fixtures .)
add_test(NAME style.function_length.no_ctags
  COMMAND ${_function_length} --ctags ${CMAKE_CURRENT_BINARY_DIR}/no-such-ctags)
set_tests_properties(style.function_length style.function_length.fixture_fails
  style.function_length.fixture_offender style.function_length.no_ctags PROPERTIES LABELS unit)
set_tests_properties(style.function_length.fixture_fails PROPERTIES WILL_FAIL TRUE)
set_tests_properties(style.function_length.fixture_offender PROPERTIES
  PASS_REGULAR_EXPRESSION "^long_function\\.cpp:3: too_long is 81 lines \\(limit 80\\)\n$")
set_tests_properties(style.function_length.no_ctags PROPERTIES
  PASS_REGULAR_EXPRESSION "not found: install universal-ctags \\(scripts/install-deps\\.sh")

# Every benchmark of the suite becomes one ctest test per label it declares.
file(GLOB _benchmarks CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/verification/benchmarks/*.json)
foreach(_file ${_benchmarks})
  file(READ ${_file} _json)
  string(JSON _name GET "${_json}" name)
  string(JSON _variants GET "${_json}" variants)
  string(JSON _n LENGTH "${_variants}")
  math(EXPR _last "${_n} - 1")
  foreach(_i RANGE ${_last})
    string(JSON _label MEMBER "${_variants}" ${_i})
    add_test(NAME benchmark.${_name}.${_label}
      COMMAND ibdem verify --only ${_name} --label ${_label} --quiet --threads 1
              --out ${CMAKE_BINARY_DIR}/verify/${_name}-${_label})
    set_tests_properties(benchmark.${_name}.${_label} PROPERTIES LABELS ${_label})
  endforeach()
endforeach()

if(IBDEM_BUILD_PERF)
  file(GLOB _perf CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/perf/*.cpp)
  if(_perf)
    add_executable(ibdem_perf ${_perf})
    target_link_libraries(ibdem_perf PRIVATE ibdem_lbm ibdem_dem ibdem_coupling benchmark::benchmark)
  endif()
endif()

# Plans through a real Slurm (tests/cluster/run.sh): each scenario starts its own one-node
# cluster (munged, slurmctld, slurmd on the loopback), so they run one at a time. Root and the
# Slurm packages are needed; without them each fails with one line naming what is missing.
foreach(_scenario label tune scancel diverge slurmd-restart)
  add_test(NAME cluster.${_scenario}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cluster/run.sh ${_scenario} $<TARGET_FILE:ibdem>)
  set_tests_properties(cluster.${_scenario} PROPERTIES LABELS cluster RUN_SERIAL TRUE TIMEOUT 900)
endforeach()
