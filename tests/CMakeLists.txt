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
ibdem_unit_tests(parallel parallel ibdem_parallel)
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

# One run on several processes (label mpi, tests/mpi): the blocks of a lattice against the
# whole one at 1 to 4 ranks (oversubscribed on small machines, which equality tests allow), and
# ibdem run under mpirun against the serial run, byte for byte. Open MPI refuses root without
# its two confirmations, and would wait for cores it does not have without oversubscription;
# oversubscribed, OpenMP's spinning threads make a 0.5 s run take 15 s (4 ranks of 2 threads on
# 2 cores), hence the passive wait policy.
if(MPI_CXX_FOUND)
  add_executable(ibdem_mpi_test mpi/block_lattice_test.cpp)
  target_link_libraries(ibdem_mpi_test PRIVATE ibdem_parallel GTest::gtest)
  set(_mpi_env OMP_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
               OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_mpi_yield_when_idle=1
               OMP_WAIT_POLICY=passive)
  foreach(_n 1 2 3 4)
    add_test(NAME mpi.block_lattice.ranks${_n}
      COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${_n} $<TARGET_FILE:ibdem_mpi_test>)
    set_tests_properties(mpi.block_lattice.ranks${_n} PROPERTIES LABELS mpi ENVIRONMENT "${_mpi_env}" TIMEOUT 300)
  endforeach()
  # The fluid benchmarks' cases, coarse and short, on lattices no rank count divides evenly:
  # B2 periodic both ways, B1 cut across its walls, S1 a box cut along each axis.
  set(_eq ${CMAKE_CURRENT_SOURCE_DIR}/mpi/equal_to_serial.sh $<TARGET_FILE:ibdem>)
  set(_cases ${PROJECT_SOURCE_DIR}/verification/cases)
  add_test(NAME mpi.run.taylor_green COMMAND ${_eq} ${_cases}/taylor_green.json ${CMAKE_BINARY_DIR}/mpi/taylor_green
    1 2 3 4 "3:[3,1]" -- --set domain.cells_across_width=33 --set "run.field_output=[0.5,1.0]")
  add_test(NAME mpi.run.poiseuille COMMAND ${_eq} ${_cases}/poiseuille.json ${CMAKE_BINARY_DIR}/mpi/poiseuille
    2 3 "4:[2,2]" "4:[4,1]" -- --set domain.cells_across_width=21 --set domain.height=0.2380952380952381
    --set run.end_time=2 --set "run.field_output=[2]")
  add_test(NAME mpi.run.duct_poiseuille COMMAND ${_eq} ${_cases}/duct_poiseuille.json ${CMAKE_BINARY_DIR}/mpi/duct
    2 3 "4:[2,2,1]" "3:[1,1,3]" "2:[2,1,1]" -- --set domain.cells_across_width=13
    --set domain.depth=0.46153846153846156 --set run.end_time=1 --set "run.field_output=[1]")
  # Disks in a fluid: C1 (the disk on a cut, then across it), D1's two disks thrown together in a
  # 2 x 2 cm box (one contact, across the cut), E1's 60 disks; every rank steps the same bodies.
  set(_dkt_contact --set domain.height=2 --set "particles.0.position=[1.0,0.9]"
      --set "particles.1.position=[1.0,1.105]" --set "particles.1.velocity=[0,-2]" --set run.end_time=0.15
      --set run.output_interval=0.005 --set "run.field_output=[0.1]")
  add_test(NAME mpi.run.single_disk COMMAND ${_eq} ${_cases}/single_disk.json ${CMAKE_BINARY_DIR}/mpi/single_disk
    2 "3:[1,3]" "4:[2,2]" "4:[4,1]" -- --set domain.cells_across_width=100 --set run.end_time=0.1
    --set "run.field_output=[0.1]")
  add_test(NAME mpi.run.dkt COMMAND ${_eq} ${_cases}/dkt.json ${CMAKE_BINARY_DIR}/mpi/dkt
    2 3 "4:[2,2]" -- ${_dkt_contact})
  add_test(NAME mpi.run.many_disks_small COMMAND ${_eq} ${_cases}/many_disks_small.json
    ${CMAKE_BINARY_DIR}/mpi/many_disks_small 2 "3:[1,3]" "4:[2,2]" -- --set run.end_time=0.3
    --set "run.field_output=[0.3]")
  # Spheres (every rank steps the same sphere; the patch's moments from the blocks that own its
  # nodes): S6's landing in a closed box (the sphere across the cuts along z, one contact with
  # the bottom wall), S6's settling array, ten Cate's E1 coarse and short, and the held spheres of
  # S2, the spherical Couette flow and S3.
  add_test(NAME mpi.run.settling_sphere_box COMMAND ${_eq} ${_cases}/settling_sphere_box.json
    ${CMAKE_BINARY_DIR}/mpi/settling_sphere_box 2 "3:[1,1,3]" "4:[1,2,2]" -- --set domain.cells_across_width=16
    --set "run.field_output=[2.6]")
  add_test(NAME mpi.run.settling_sphere COMMAND ${_eq} ${_cases}/settling_sphere.json
    ${CMAKE_BINARY_DIR}/mpi/settling_sphere 2 "3:[1,3,1]" "4:[2,2,1]" -- --set domain.cells_across_width=16
    --set run.end_time=1 --set "run.field_output=[1]")
  add_test(NAME mpi.run.ten_cate COMMAND ${_eq} ${_cases}/ten_cate.json ${CMAKE_BINARY_DIR}/mpi/ten_cate
    2 "3:[3,1,1]" "4:[2,1,2]" -- --set domain.cells_across_width=40 --set run.end_time=0.5 --set fluid.density=970
    --set fluid.kinematic_viscosity=0.0003845360824742268 --set fluid.tau=0.8)
  # S7's two spheres thrown together across the cut along z at 3 ranks (5 contact episodes): both
  # spheres' markers on one patch, the pair's contact in the DEM of every rank.
  set(_pair_contact --set domain.cells_across_width=30 --set domain.depth=2
      --set "particles.0.position=[0.5,0.5,1.2]" --set "particles.1.position=[0.49,0.5,1.41]"
      --set "particles.1.velocity=[0,0,-2]" --set run.end_time=0.3 --set run.output_interval=0.005)
  add_test(NAME mpi.run.sphere_pair COMMAND ${_eq} ${_cases}/sphere_pair.json ${CMAKE_BINARY_DIR}/mpi/sphere_pair
    2 "3:[1,1,3]" "4:[2,1,2]" -- ${_pair_contact} --set "run.field_output=[0.1]")
  add_test(NAME mpi.run.sphere_array COMMAND ${_eq} ${_cases}/sphere_array.json ${CMAKE_BINARY_DIR}/mpi/sphere_array
    2 "3:[1,3,1]" "4:[2,2,1]" -- --set domain.cells_across_width=16 --set run.end_time=1)
  add_test(NAME mpi.run.spherical_couette COMMAND ${_eq} ${_cases}/spherical_couette.json
    ${CMAKE_BINARY_DIR}/mpi/spherical_couette 2 "3:[1,3,1]" "4:[2,2,1]" -- --set domain.cells_across_width=16
    --set run.end_time=1)
  add_test(NAME mpi.run.sphere_wall COMMAND ${_eq} ${_cases}/sphere_wall.json ${CMAKE_BINARY_DIR}/mpi/sphere_wall
    2 "3:[1,1,3]" "4:[2,2,1]" -- --set domain.cells_across_width=24 --set run.end_time=2)
  # The plane's held bodies: B5's periodic array (the coupled solver's fixed disk), B3's circles
  # and the disk held near a wall (markers forced on a box of nodes read from the blocks).
  add_test(NAME mpi.run.periodic_array COMMAND ${_eq} ${_cases}/periodic_array.json
    ${CMAKE_BINARY_DIR}/mpi/periodic_array 2 "3:[1,3]" "4:[4,1]" -- --set run.end_time=0.05)
  add_test(NAME mpi.run.circular_couette COMMAND ${_eq} ${_cases}/circular_couette.json
    ${CMAKE_BINARY_DIR}/mpi/circular_couette 2 "3:[3,1]" "4:[2,2]" -- --set run.end_time=0.1)
  add_test(NAME mpi.run.disk_wall COMMAND ${_eq} ${_cases}/disk_wall.json ${CMAKE_BINARY_DIR}/mpi/disk_wall
    2 "3:[1,3]" "4:[2,2]" -- --set run.end_time=0.1)
  # B4's channel: the inflow ramp handed to the blocks at its inlet, the windows' pressure
  # difference and control surfaces read from the nodes about the body gathered at every step,
  # and the stop once steady (at t = 4.6) decided on rank 0.
  add_test(NAME mpi.run.cylinder_drag COMMAND ${_eq} ${_cases}/cylinder_drag.json ${CMAKE_BINARY_DIR}/mpi/cylinder_drag
    2 "3:[3,1]" "4:[2,2]" -- --set domain.cells_across_width=220 --set fluid.inlet.ramp_time=0.2
    --set run.end_time=8 --set run.steady_tolerance=0.05)
  # Checkpointed on 4 ranks at an odd step (the in-place kernel's swapped layout), resumed on 2, 1
  # and 3; on 3 ranks at an even step with the two-lattice kernel, resumed on 4 and 1.
  set(_res ${CMAKE_CURRENT_SOURCE_DIR}/mpi/resume_across_ranks.sh $<TARGET_FILE:ibdem> ${_cases}/dkt.json)
  add_test(NAME mpi.resume.in_place COMMAND ${_res} ${CMAKE_BINARY_DIR}/mpi/resume_in_place 151 4 2 1 3 --
    ${_dkt_contact} --set run.checkpoint_interval=0.05)
  add_test(NAME mpi.resume.fused COMMAND ${_res} ${CMAKE_BINARY_DIR}/mpi/resume_fused 12 3 4 1 --
    ${_dkt_contact} --set run.checkpoint_interval=0.05 --set fluid.collision=fused)
  # S7's pair thrown together (the sphere run's loop, verification/run/lattice_loop.hpp): stopped
  # on 3 ranks at step 9, inside the pair's contact, resumed on 2, 1 and 4.
  add_test(NAME mpi.resume.sphere_pair COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/resume_across_ranks.sh
    $<TARGET_FILE:ibdem> ${_cases}/sphere_pair.json ${CMAKE_BINARY_DIR}/mpi/resume_sphere_pair 9 3 2 1 4 --
    ${_pair_contact} --set "run.field_output=[0.02,0.25]" --set run.checkpoint_interval=0.0139)
  # A fluid alone in a box (S1's duct, the same loop without bodies): stopped on 3 ranks, resumed on
  # 2, 1 and 4.
  add_test(NAME mpi.resume.duct COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/resume_across_ranks.sh
    $<TARGET_FILE:ibdem> ${_cases}/duct_poiseuille.json ${CMAKE_BINARY_DIR}/mpi/resume_duct 7 3 2 1 4 --
    --set domain.cells_across_width=13 --set domain.depth=0.46153846153846156 --set run.end_time=1
    --set "run.field_output=[0.5]" --set run.checkpoint_interval=0.1)
  # B4's channel stopped on 3 ranks after the ramp, where only the nodes about the disk are gathered
  # at each step (the checkpoint gathers the whole lattice), resumed on 2, 1 and 4.
  add_test(NAME mpi.resume.cylinder_drag COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/resume_across_ranks.sh
    $<TARGET_FILE:ibdem> ${_cases}/cylinder_drag.json ${CMAKE_BINARY_DIR}/mpi/resume_cylinder_drag 1500 3 2 1 4 --
    --set domain.cells_across_width=220 --set fluid.inlet.ramp_time=0.2 --set run.end_time=3
    --set run.steady_tolerance=0.05 --set run.checkpoint_interval=0.1)
  # B3's circles (the lattice loop) and B5's disk held in its array (the coupled solver's own loop):
  # stopped on 3 ranks after the first row, resumed on 2, 1 and 4.
  add_test(NAME mpi.resume.circular_couette COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/resume_across_ranks.sh
    $<TARGET_FILE:ibdem> ${_cases}/circular_couette.json ${CMAKE_BINARY_DIR}/mpi/resume_circular_couette 150 3 2 1 4 --
    --set run.end_time=0.5 --set run.output_interval=0.1 --set "run.field_output=[0.2]"
    --set run.checkpoint_interval=0.05)
  add_test(NAME mpi.resume.periodic_array COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/resume_across_ranks.sh
    $<TARGET_FILE:ibdem> ${_cases}/periodic_array.json ${CMAKE_BINARY_DIR}/mpi/resume_periodic_array 600 3 2 1 4 --
    --set run.end_time=0.5 --set run.output_interval=0.1 --set run.checkpoint_interval=0.05)
  # A rank killed with SIGKILL once the first checkpoint is on disk (C1's disk): rank 1 of 3 (rank
  # 0 names it and the checkpoint's step) and rank 0 of 2 (rank 1 names it); one line, no outputs,
  # the checkpoint resumed on one process to the straight run's bytes.
  set(_lost ${CMAKE_CURRENT_SOURCE_DIR}/mpi/rank_lost.sh $<TARGET_FILE:ibdem> ${_cases}/single_disk.json)
  add_test(NAME mpi.lost.rank1_of_3 COMMAND ${_lost} ${CMAKE_BINARY_DIR}/mpi/lost_rank1 3 1 --
    --set run.end_time=0.5 --set run.checkpoint_interval=0.05)
  add_test(NAME mpi.lost.rank0_of_2 COMMAND ${_lost} ${CMAKE_BINARY_DIR}/mpi/lost_rank0 2 0 --
    --set run.end_time=0.5 --set run.checkpoint_interval=0.05)
  # Refused before the run, in one line from rank 0.
  add_test(NAME mpi.refuses.dry COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 $<TARGET_FILE:ibdem> run
    ${_cases}/dry_head_on.json --out ${CMAKE_BINARY_DIR}/mpi/refused --quiet)
  set_tests_properties(mpi.refuses.dry PROPERTIES PASS_REGULAR_EXPRESSION
    "ibdem: error: run: a dry run \\(no fluid\\) runs on one process only, not on 2; launch this case without mpirun\n")
  add_test(NAME mpi.refuses.blocks COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 3 $<TARGET_FILE:ibdem> run
    ${_cases}/taylor_green.json --out ${CMAKE_BINARY_DIR}/mpi/refused --quiet --set "run.decomposition=[2,2]")
  set_tests_properties(mpi.refuses.blocks PROPERTIES PASS_REGULAR_EXPRESSION
    "ibdem: error: run.decomposition: cannot run on 3 ranks: blocks 2 x 2 x 1 are not one per rank of 3\n")
  add_test(NAME mpi.refuses.verify COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 $<TARGET_FILE:ibdem> verify
    --label verification --out ${CMAKE_BINARY_DIR}/mpi/refused)
  set_tests_properties(mpi.refuses.verify PROPERTIES PASS_REGULAR_EXPRESSION
    "ibdem: error: verify: runs on one process \\(only ibdem run runs on several; launch this without mpirun\\)\n")
  set_tests_properties(mpi.run.taylor_green mpi.run.poiseuille mpi.run.duct_poiseuille mpi.run.single_disk
    mpi.run.dkt mpi.run.many_disks_small mpi.run.settling_sphere_box mpi.run.settling_sphere mpi.run.ten_cate mpi.run.sphere_pair
    mpi.run.sphere_array mpi.run.spherical_couette mpi.run.sphere_wall mpi.run.periodic_array
    mpi.run.circular_couette mpi.run.disk_wall mpi.run.cylinder_drag mpi.resume.in_place mpi.resume.fused mpi.resume.sphere_pair mpi.resume.duct mpi.resume.cylinder_drag mpi.resume.circular_couette
    mpi.resume.periodic_array mpi.lost.rank1_of_3 mpi.lost.rank0_of_2 mpi.refuses.dry
    mpi.refuses.blocks mpi.refuses.verify PROPERTIES LABELS mpi ENVIRONMENT "${_mpi_env};MPIEXEC=${MPIEXEC_EXECUTABLE}"
    TIMEOUT 600)
endif()

# Plans through a real Slurm (tests/cluster/run.sh): each scenario starts its own one-node
# cluster (munged, slurmctld, slurmd on the loopback), so they run one at a time. Root and the
# Slurm packages are needed; without them each fails with one line naming what is missing.
foreach(_scenario label tune scancel diverge slurmd-restart ranks)
  add_test(NAME cluster.${_scenario}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cluster/run.sh ${_scenario} $<TARGET_FILE:ibdem>)
  set_tests_properties(cluster.${_scenario} PROPERTIES LABELS cluster RUN_SERIAL TRUE TIMEOUT 900)
endforeach()
