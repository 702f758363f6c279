# The fault suite (label `faults`, a few seconds each; `ctest -L faults`): what the tools do with
# a full disk, a write error, a damaged or odd input and a value outside a law's domain. Each
# case checks for one clear line on stderr (or a logged FMI reason) and a non-zero exit, never a
# crash or a wrong answer with exit 0. The full-disk cases mount a small tmpfs and are reported
# as skipped where mounting is not allowed (not root).
set(faults_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(work ${CMAKE_CURRENT_BINARY_DIR})

# dem/io: atomic files, full disk and /dev/full for every writer, HDF5 without a crash, CSV BOMs.
add_executable(test_faults_io test_write_faults.cpp)
target_link_libraries(test_faults_io PRIVATE sscm_io GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_faults_io TEST_PREFIX "faults." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60 LABELS faults)

# The surrogate FMUs refuse the same strains (fmi2Discard with the reason); the glue's Booleans.
if(TARGET sscm_linear_fmu AND TARGET sscm_rticm_fmu)
  add_executable(test_faults_fmu test_surrogate_domain.cpp)
  target_include_directories(test_faults_fmu PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/coupling/fmi2)
  target_link_libraries(test_faults_fmu PRIVATE GTest::gtest GTest::gtest_main ${CMAKE_DL_LIBS})
  foreach(id linear rticm rve)
    string(TOUPPER ${id} ID)
    if(TARGET sscm_${id}_fmu)
      get_target_property(so sscm_${id}_fmu SSCM_FMU_SO)
      get_target_property(dir sscm_${id}_fmu SSCM_FMU_DIR)
      target_compile_definitions(test_faults_fmu PRIVATE SSCM_${ID}_SO="${so}" SSCM_${ID}_FMU_DIR="${dir}")
      add_dependencies(test_faults_fmu sscm_${id}_fmu)
    endif()
  endforeach()
  gtest_discover_tests(test_faults_fmu TEST_PREFIX "faults." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60 LABELS faults)
endif()

# The column solver in process: damaged checkpoints, inputs edited before a restart, a full disk
# at every output and in the middle of a run, an earlier run's outputs, a flat rate window.
add_executable(test_faults_column test_column_faults.cpp ${PROJECT_SOURCE_DIR}/tests/reservoir/petsc_main.cpp)
target_link_libraries(test_faults_column PRIVATE sscm_reservoir GTest::gtest)
gtest_discover_tests(test_faults_column TEST_PREFIX "faults." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60 LABELS faults)

set(expect_error ${faults_dir}/expect_error.sh)
set(full_disk ${faults_dir}/full_disk.sh)
set(fault_cli_tests "")

# sscm-rve run on a 40 KiB disk: curves.csv fits, results.h5 does not. One line, exit 1, no
# summary.json (the stale one of an "earlier run" removed), no temporary left.
add_test(NAME faults.rve_run_full_disk
  COMMAND ${full_disk} 40k ${work}/rve_disk run/summary.json
          $<TARGET_FILE:sscm-rve> run ${PROJECT_SOURCE_DIR}/tests/dem/apps/tiny_hydrostatic.toml
          --out ${work}/rve_disk/run --threads 1 --quiet --no-plot)
set_tests_properties(faults.rve_run_full_disk PROPERTIES
  ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;SSCM_RVE_CACHE_DIR=${work}/rve_cache")
list(APPEND fault_cli_tests faults.rve_run_full_disk)

# sscm-rve run on a cyclic triaxial case that unloads every 1e-9 MPa (about 2e12 stages): refused
# before the sample is made, with the estimated stage count.
add_test(NAME faults.rve_run_endless_cycles
  COMMAND ${expect_error} "protocol.cycle_increment_MPa: 1e-9 MPa plans 200000000000"
          $<TARGET_FILE:sscm-rve> run ${faults_dir}/endless_cycles.toml --out ${work}/rve_endless --threads 1
          --quiet --no-plot)
list(APPEND fault_cli_tests faults.rve_run_endless_cycles)

# sscm-column (the linear column, 10 steps) on a disk that fills at its second checkpoint (32 KiB)
# or at column.h5 (48 KiB): one line and exit 1, not HDF5's SIGSEGV at exit (dem/io/h5.hpp: the
# files are written through memory).
foreach(size 32k 48k)
  add_test(NAME faults.column_full_disk_${size}
    COMMAND ${full_disk} ${size} ${work}/column_disk_${size} - $<TARGET_FILE:sscm-column>
            ${PROJECT_SOURCE_DIR}/cases/column/linear_uniform/column.toml --out ${work}/column_disk_${size}/run
            --no-plot --quiet)
  list(APPEND fault_cli_tests faults.column_full_disk_${size})
endforeach()

if(TARGET sscm_linear_fmu)
  get_target_property(linear_fmu sscm_linear_fmu SSCM_FMU_FILE)
  # 400 steps of about 200 bytes each on an 8 KiB disk: the CSV does not fit.
  set(many_eps "1e-6")
  foreach(k RANGE 2 400)
    string(APPEND many_eps ",${k}e-6")
  endforeach()
  add_test(NAME faults.fmu_run_full_disk
    COMMAND ${full_disk} 8k ${work}/fmu_disk - $<TARGET_FILE:sscm-fmu-run> ${linear_fmu} --eps ${many_eps}
            --out ${work}/fmu_disk/run.csv)
  add_test(NAME faults.fmu_run_out_dev_full
    COMMAND ${expect_error} "cannot write '/dev/full'" $<TARGET_FILE:sscm-fmu-run> ${linear_fmu} --eps 1e-3
            --out /dev/full)
  add_test(NAME faults.fmu_run_empty_eps
    COMMAND ${expect_error} "--eps: no value given" $<TARGET_FILE:sscm-fmu-run> ${linear_fmu} --eps ""
            --out ${work}/fmu_empty_eps.csv)
  add_test(NAME faults.fmu_run_empty_eps_item
    COMMAND ${expect_error} "--eps: '1e-4,,2e-4': item 2 is empty" $<TARGET_FILE:sscm-fmu-run> ${linear_fmu}
            --eps 1e-4,,2e-4 --out ${work}/fmu_empty_item.csv)
  add_test(NAME faults.fmu_run_set_two_values
    COMMAND ${expect_error} "--set porosity: '0.2,0.3' holds 2 values" $<TARGET_FILE:sscm-fmu-run> ${linear_fmu}
            --eps 1e-3 --set porosity=0.2,0.3 --out ${work}/fmu_two_values.csv)
  list(APPEND fault_cli_tests faults.fmu_run_full_disk faults.fmu_run_out_dev_full faults.fmu_run_empty_eps
       faults.fmu_run_empty_eps_item faults.fmu_run_set_two_values)
endif()

if(TARGET sscm_rve_fmu)
  # Integer and Boolean parameters are exact: refused before the FMU is initialised (no sample made).
  get_target_property(rve_fmu sscm_rve_fmu SSCM_FMU_FILE)
  add_test(NAME faults.fmu_run_integer_not_integer
    COMMAND ${expect_error} "seed is an Integer parameter; '1.5' is not a 32-bit integer"
            $<TARGET_FILE:sscm-fmu-run> ${rve_fmu} --eps 1e-4 --set seed=1.5 --out ${work}/fmu_seed.csv)
  add_test(NAME faults.fmu_run_boolean_not_0_or_1
    COMMAND ${expect_error} "use_cache is a Boolean parameter; '2' is not 0, 1, true or false"
            $<TARGET_FILE:sscm-fmu-run> ${rve_fmu} --eps 1e-4 --set use_cache=2 --out ${work}/fmu_bool.csv)
  list(APPEND fault_cli_tests faults.fmu_run_integer_not_integer faults.fmu_run_boolean_not_0_or_1)
endif()

# sscm-column, a six-block RTiCM column (82 steps, about 1 s):
set(column_case ${PROJECT_SOURCE_DIR}/cases/column/rticm_history/column.toml)
# on a 16 KiB disk: the checkpoint does not fit; one line, exit 1, the stale summary.json of an
# "earlier run" removed, no temporary left.
add_test(NAME faults.column_full_disk
  COMMAND ${full_disk} 16k ${work}/column_disk run/summary.json
          $<TARGET_FILE:sscm-column> ${column_case} --out ${work}/column_disk/run --quiet --no-plot)
# the same on two ranks: rank 0's write error stops both ranks with the one line.
add_test(NAME faults.column_full_disk_two_ranks
  COMMAND ${full_disk} 64k ${work}/column_disk2 run/summary.json
          ${MPIEXEC_EXECUTABLE} --quiet --oversubscribe -n 2
          $<TARGET_FILE:sscm-column> ${column_case} --out ${work}/column_disk2/run --quiet --no-plot)
# a max_step_bar that would take more than 100,000 steps is refused before any, with the count.
add_test(NAME faults.column_max_step_too_small
  COMMAND ${expect_error} "pressure.max_step_bar: max_step 1e-06 bar plans"
          $<TARGET_FILE:sscm-column> ${column_case} --set pressure.max_step_bar=1e-6
          --out ${work}/column_tiny_step --quiet --no-plot)
# more ranks than the Newton solver's nodes: one line, not PETSc's traceback (mpiexec --quiet
# keeps its own notice of a failed job off stderr).
add_test(NAME faults.column_more_ranks_than_nodes
  COMMAND ${expect_error} "3 MPI ranks for a column of 1 block (2 nodes)"
          ${MPIEXEC_EXECUTABLE} --quiet --oversubscribe -n 3
          $<TARGET_FILE:sscm-column> ${column_case} --set column.blocks=1 --out ${work}/column_np3 --quiet --no-plot)
# a PETSc error (an unknown solver type): PETSc's message in one line, not its traceback.
add_test(NAME faults.column_petsc_error
  COMMAND ${expect_error} "PETSc error in SNESSetFromOptions: Unable to find requested SNES type bogus"
          $<TARGET_FILE:sscm-column> ${column_case} --out ${work}/column_petsc --quiet --no-plot -snes_type bogus)
set_tests_properties(faults.column_full_disk_two_ranks faults.column_more_ranks_than_nodes PROPERTIES
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_WAIT_POLICY=PASSIVE")
list(APPEND fault_cli_tests faults.column_full_disk faults.column_full_disk_two_ranks faults.column_max_step_too_small
     faults.column_more_ranks_than_nodes faults.column_petsc_error)

set_tests_properties(${fault_cli_tests} PROPERTIES LABELS faults TIMEOUT 60 SKIP_RETURN_CODE 77)

# sscm-column killed with SIGKILL part way (the RTiCM column in 1-bar steps, about 275 steps),
# then --restart from the checkpoint it left: the logs equal, bitwise, those of a run never stopped.
add_test(NAME faults.column_kill_restart
  COMMAND ${faults_dir}/kill_restart.sh $<TARGET_FILE:sscm-column>
          ${PROJECT_SOURCE_DIR}/cases/column/rticm_history/column.toml ${work}/kill_restart
          --set pressure.max_step_bar=1 --set solver.checkpoint_interval_s=0)
set_tests_properties(faults.column_kill_restart PROPERTIES LABELS faults TIMEOUT 120)
