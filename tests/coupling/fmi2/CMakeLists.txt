# Conformance tests of the shared FMI 2.0 glue, through the packaged sscm_linear FMU.
set(SSCM_LINEAR_FMU_DIR ${CMAKE_BINARY_DIR}/fmu/sscm_linear)
set(SSCM_LINEAR_SO ${SSCM_LINEAR_FMU_DIR}/binaries/linux64/sscm_linear.so)

add_executable(test_fmi2_conformance test_fmu_conformance.cpp)
target_include_directories(test_fmi2_conformance PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(test_fmi2_conformance PRIVATE GTest::gtest_main ${CMAKE_DL_LIBS})
target_compile_definitions(test_fmi2_conformance PRIVATE SSCM_LINEAR_SO="${SSCM_LINEAR_SO}"
                                                         SSCM_LINEAR_FMU_DIR="${SSCM_LINEAR_FMU_DIR}")
add_dependencies(test_fmi2_conformance sscm_linear_fmu)
gtest_discover_tests(test_fmi2_conformance TEST_PREFIX "fmi2." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# The packaging checks (exports, archive, ldd, XML schema) of this and the other FMUs are in
# tests/coupling/CMakeLists.txt.

# The project's FMI 2.0 declarations against the standard's headers (static_asserts), built only
# with a folder with the standard's C headers, given by SSCM_FMI2_HEADERS_DIR; the project does not
# ship them, and without them the test is reported as skipped (as the schema checks are).
set(SSCM_FMI2_HEADERS_DIR ${PROJECT_SOURCE_DIR}/../shared/fmi2-headers CACHE PATH
    "Folder with the FMI 2.0 standard's C headers (fmi2Functions.h)")
if(EXISTS ${SSCM_FMI2_HEADERS_DIR}/fmi2Functions.h)
  add_executable(test_fmi2_abi test_fmi2_abi.cpp)
  target_include_directories(test_fmi2_abi PRIVATE ${PROJECT_SOURCE_DIR} ${SSCM_FMI2_HEADERS_DIR})
  target_link_libraries(test_fmi2_abi PRIVATE GTest::gtest_main)
  gtest_discover_tests(test_fmi2_abi TEST_PREFIX "fmi2." DISCOVERY_TIMEOUT 60)
else()
  add_test(NAME fmi2.abi_against_standard_headers
    COMMAND sh -c "echo 'SKIP: needs the FMI 2.0 headers in ${SSCM_FMI2_HEADERS_DIR} (set SSCM_FMI2_HEADERS_DIR)'; exit 77")
  set_tests_properties(fmi2.abi_against_standard_headers PROPERTIES SKIP_RETURN_CODE 77)
endif()
