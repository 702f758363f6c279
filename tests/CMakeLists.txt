# One GoogleTest executable per source folder; every TEST is its own CTest entry.
function(sscm_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE sscm_dem GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE SSCM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             SSCM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # Passive OpenMP waiting: two-thread tests stay fast when ctest -j2 oversubscribes the cores.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
endfunction()

sscm_test(test_dem_core
  dem/core/test_collision.cpp
  dem/core/test_energy.cpp
  dem/core/test_rolling.cpp
  dem/core/test_walls_stress.cpp
  dem/core/test_neighbour.cpp
  dem/core/test_determinism.cpp
  dem/core/test_worker_governor.cpp
  dem/core/test_history_retention.cpp
  dem/core/test_mass_scale.cpp
  dem/core/test_affine_flow.cpp)
sscm_test(test_dem_config dem/config/test_sample_config.cpp dem/config/test_run_case.cpp)
sscm_test(test_dem_common dem/common/test_common.cpp)
sscm_test(test_dem_io dem/io/test_io.cpp dem/io/test_json.cpp dem/io/test_plot_script.cpp)
sscm_test(test_dem_packing dem/packing/test_packing.cpp)
sscm_test(test_dem_contact dem/contact/test_sscm.cpp dem/contact/test_correlations.cpp)
sscm_test(test_dem_rve dem/rve/test_rve.cpp dem/rve/test_checkpoint.cpp dem/rve/test_protocol.cpp
  dem/rve/test_control_accuracy.cpp dem/rve/test_consolidation_cache.cpp
  dem/rve/test_output.cpp)

# The layers (cmake/layers.cmake): the repository passes its check, and planted back-edges fail it.
add_test(NAME layer_check_names_back_edges
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/layer_check
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/layer_check.cmake)
# The tree is formatted by its .clang-format (clang-format 14; skipped when it is not installed).
find_program(SSCM_CLANG_FORMAT NAMES clang-format-14 clang-format)
if(SSCM_CLANG_FORMAT)
  add_test(NAME format_matches_clang_format
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DCLANG_FORMAT=${SSCM_CLANG_FORMAT}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/format_check.cmake)
else()
  message(STATUS "clang-format not found: the format test is left out (bash .ci/install-deps installs it)")
endif()
# Every results table in the markdown files is the one its results file gives (cases/tables.py).
find_program(SSCM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SSCM_PYTHON3)
  add_test(NAME docs_tables_match_their_results_files
    COMMAND ${SSCM_PYTHON3} ${PROJECT_SOURCE_DIR}/cases/tables.py --check)
  # The main job's uncertainty budget: every part a column, measured or marked (make_log.py).
  add_test(NAME zeerijp3a_log_budget_columns
    COMMAND ${SSCM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cases/make_log_budget.py)
endif()
# The surrogate FMUs' binaries need only the C and C++ runtime: nothing of the DEM comes with them.
foreach(fmu sscm_linear sscm_rticm)
  add_test(NAME fmu_${fmu}_needs_only_the_runtime
    COMMAND ${CMAKE_COMMAND} -DREADELF=${CMAKE_READELF} -DSO=$<TARGET_FILE:${fmu}>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/runtime_only.cmake)
endforeach()

# Command-line behaviour: a bad case file gives one clear line naming the key, and exit 1.
foreach(bad missing_key wrong_unit porosity_range dmin_gt_dmax)
  add_test(NAME cli_bad_case_${bad}
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:sscm-rve>
            -DCASE=${CMAKE_CURRENT_SOURCE_DIR}/dem/apps/bad_cases/${bad}.toml
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_bad_${bad}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/dem/apps/expect_one_line_error.cmake)
endforeach()

# No source-tree path in an app or FMU, and the plot script found beside a relocated sscm-rve.
set(sscm_apps sscm-rve sscm-bench sscm-column sscm-fmu-run sscm-point-bench sscm_rve sscm_linear sscm_rticm)
set(sscm_app_files "")
foreach(app ${sscm_apps})
  list(APPEND sscm_app_files $<TARGET_FILE:${app}>)
endforeach()
add_test(NAME no_source_path_in_binaries
  COMMAND ${CMAKE_COMMAND} "-DFILES=${sscm_app_files}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DBUILD_DIR=${PROJECT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/dem/apps/no_source_path.cmake)
add_test(NAME cli_run_plot_from_relocated_build
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:sscm-rve> -DSHARE=${SSCM_SHARE_DIR}
          -DCASE=${CMAKE_CURRENT_SOURCE_DIR}/dem/apps/tiny_hydrostatic.toml
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/relocated_plot
          -P ${CMAKE_CURRENT_SOURCE_DIR}/dem/apps/relocated_plot.cmake)
set_tests_properties(cli_run_plot_from_relocated_build PROPERTIES TIMEOUT 300
  ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;SSCM_RVE_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/rve_run_cache")

# summary.json is valid JSON. The tests that write one (sscm-rve pack and run below, on a tiny
# sample whose name needs escaping, and the column tests in reservoir/) are setups of the
# fixture summary_json_writers; summary_json_files_parse runs after all of them and parses every
# summary.json under this build folder strictly (so `ctest -R summary_json` runs the writers too).
add_executable(check_json_files dem/io/check_json_files.cpp)
target_link_libraries(check_json_files PRIVATE nlohmann_json::nlohmann_json)
add_test(NAME cli_pack_writes_summary
  COMMAND sscm-rve pack ${CMAKE_CURRENT_SOURCE_DIR}/dem/apps/tiny_sample.toml
          --out ${CMAKE_CURRENT_BINARY_DIR}/cli_pack_tiny --quiet)
add_test(NAME cli_run_writes_summary
  COMMAND sscm-rve run ${CMAKE_CURRENT_SOURCE_DIR}/dem/apps/tiny_hydrostatic.toml
          --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run_tiny --threads 1 --quiet --no-plot)
set_tests_properties(cli_pack_writes_summary cli_run_writes_summary PROPERTIES
  FIXTURES_SETUP summary_json_writers TIMEOUT 300
  ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;SSCM_RVE_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/rve_run_cache")
# The consolidated-state cache of sscm-rve run: saved once, reused, same curves as without it.
add_test(NAME cli_run_reuses_the_consolidated_state
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:sscm-rve> -DCASE=${CMAKE_CURRENT_SOURCE_DIR}/dem/apps/tiny_hydrostatic.toml
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cache_reuse -P ${CMAKE_CURRENT_SOURCE_DIR}/dem/apps/cache_reuse.cmake)
set_tests_properties(cli_run_reuses_the_consolidated_state PROPERTIES TIMEOUT 300 ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)

add_subdirectory(coupling)
add_subdirectory(reservoir)
add_subdirectory(faults)

add_test(NAME summary_json_files_parse COMMAND check_json_files ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(summary_json_files_parse PROPERTIES FIXTURES_REQUIRED summary_json_writers)
