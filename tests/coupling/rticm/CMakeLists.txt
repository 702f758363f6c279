# Tests of the RTiCM surrogate: the plain class (always) and, when the FMU is built, the FMU as
# an importer sees it (dlopen of the packaged .so; helper from tests/coupling/fmi2).
add_executable(test_coupling_rticm test_rticm.cpp)
target_link_libraries(test_coupling_rticm PRIVATE sscm_rticm_core GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_coupling_rticm DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

if(TARGET sscm_rticm_fmu)
  get_target_property(rticm_fmu_dir sscm_rticm_fmu SSCM_FMU_DIR)
  get_target_property(rticm_fmu_so sscm_rticm_fmu SSCM_FMU_SO)
  add_executable(test_coupling_rticm_fmu test_rticm_fmu.cpp)
  target_include_directories(test_coupling_rticm_fmu PRIVATE ${PROJECT_SOURCE_DIR}/tests/coupling/fmi2)
  target_link_libraries(test_coupling_rticm_fmu PRIVATE sscm_rticm_core GTest::gtest GTest::gtest_main ${CMAKE_DL_LIBS})
  target_compile_definitions(test_coupling_rticm_fmu PRIVATE SSCM_RTICM_SO="${rticm_fmu_so}"
                                                             SSCM_RTICM_FMU_DIR="${rticm_fmu_dir}")
  add_dependencies(test_coupling_rticm_fmu sscm_rticm_fmu)  # the packaged FMU, not just the .so
  gtest_discover_tests(test_coupling_rticm_fmu DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()
