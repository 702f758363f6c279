# Tests of the column solver (reservoir/): closed forms, invariants, refusals, restart, MPI,
# a DEM column end to end, and one-line errors for bad case files.
add_executable(test_reservoir petsc_main.cpp test_column.cpp test_dem_column.cpp test_zeerijp_case.cpp
                              test_schedule.cpp test_petsc_options.cpp)
target_link_libraries(test_reservoir PRIVATE sscm_reservoir GTest::gtest)
target_compile_definitions(test_reservoir PRIVATE SSCM_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out"
                                                 SSCM_LINEAR_FMU="${CMAKE_BINARY_DIR}/fmu/sscm_linear.fmu"
                                                 SSCM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_reservoir sscm_linear_fmu)
gtest_discover_tests(test_reservoir DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
# gtest_discover_tests flattens list-valued PROPERTIES (CMake 3.25: a two-variable ENVIRONMENT
# lost its second variable), so the environment is set on the discovered tests by a CTest
# include file read after the discovery's, together with the fixture summary_json_writers
# (each column run writes a summary.json; summary_json_files_parse in tests/ checks them).
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/test_reservoir_properties.cmake @ONLY CONTENT [=[
if(test_reservoir_TESTS)
  set_tests_properties(${test_reservoir_TESTS} PROPERTIES
    ENVIRONMENT "SSCM_RVE_CACHE_DIR=@CMAKE_CURRENT_BINARY_DIR@/rve_cache;OMP_WAIT_POLICY=PASSIVE"
    FIXTURES_SETUP summary_json_writers)
endif()
]=])
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/test_reservoir_properties.cmake)

# Bad input: one line on stderr naming the key, a non-zero exit (sscm-column exits 1 for a bad
# case; 2 is kept for a run that stopped).
foreach(bad overlapping_depths history_too_short porosity_outside_dem max_step_zero max_step_days_negative
            unknown_kind fmu_missing
            grain_density_in_g_cm3 c_m_far_too_large)
  add_test(NAME column_bad_case_${bad}
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:sscm-column>
            -DCASE=${CMAKE_CURRENT_SOURCE_DIR}/bad_cases/${bad}.toml
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bad_${bad} -DSUBCOMMAND= -DEXTRA=--no-plot
            -P ${PROJECT_SOURCE_DIR}/tests/dem/apps/expect_one_line_error.cmake)
endforeach()

# MPI: two ranks give the same compaction log as one (6 RTiCM points spread 3 + 3).
add_test(NAME column_mpi_two_ranks_equal_one
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:sscm-column> -DMPIEXEC=${MPIEXEC_EXECUTABLE}
          -DCASE=${PROJECT_SOURCE_DIR}/cases/column/rticm_history/column.toml
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/mpi -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_ranks.cmake)
set_tests_properties(column_mpi_two_ranks_equal_one PROPERTIES TIMEOUT 300 FIXTURES_SETUP summary_json_writers)
# The same with the decoupled update, whose ranks drive their own points without a batch per
# iteration.
add_test(NAME column_mpi_two_ranks_equal_one_decoupled
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:sscm-column> -DMPIEXEC=${MPIEXEC_EXECUTABLE}
          -DCASE=${PROJECT_SOURCE_DIR}/cases/column/rticm_history/column.toml -DSET=solver.method=decoupled
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/mpi_decoupled -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_ranks.cmake)
set_tests_properties(column_mpi_two_ranks_equal_one_decoupled PROPERTIES TIMEOUT 300)
