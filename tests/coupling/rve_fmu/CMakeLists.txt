# The RVE material point (no FMI) and the sscm_rve FMU.
add_executable(test_rve_point test_rve_point.cpp)
target_link_libraries(test_rve_point PRIVATE sscm_rve_point GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_rve_point DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
add_executable(test_point_fields test_point_fields.cpp)
target_link_libraries(test_point_fields PRIVATE sscm_rve_point GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_point_fields DISCOVERY_TIMEOUT 60)

if(TARGET sscm_rve_fmu)
  get_target_property(rve_fmu_file sscm_rve_fmu SSCM_FMU_FILE)
  get_target_property(rve_fmu_so sscm_rve_fmu SSCM_FMU_SO)
  get_target_property(rve_fmu_xml sscm_rve_fmu SSCM_FMU_XML)
  add_executable(test_rve_fmu test_rve_fmu.cpp)
  target_link_libraries(test_rve_fmu PRIVATE sscm_importer sscm_rve_point GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_rve_fmu PRIVATE SSCM_RVE_FMU="${rve_fmu_file}"
                                                  SSCM_TEST_BINARY="$<TARGET_FILE:test_rve_fmu>")
  add_dependencies(test_rve_fmu sscm_rve_fmu)
  gtest_discover_tests(test_rve_fmu DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

# cases/KEYS.md is what the settings tables give (regenerate: build/bin/sscm-keys > cases/KEYS.md).
add_test(NAME keys_md_current COMMAND sscm-keys --check ${PROJECT_SOURCE_DIR}/cases/KEYS.md)
