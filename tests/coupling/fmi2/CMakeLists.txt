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

# Exactly the 34 fmi2 functions are exported, nothing else.
add_test(NAME fmi2.linear_exports_only_fmi2
  COMMAND ${CMAKE_COMMAND} -DSO=${SSCM_LINEAR_SO} -DNM=${CMAKE_NM} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)
# The archive layout, and that every dependency of the .so resolves.
add_test(NAME fmi2.linear_archive_layout
  COMMAND ${CMAKE_COMMAND} -DFMU=${CMAKE_BINARY_DIR}/fmu/sscm_linear.fmu -DID=sscm_linear
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_archive.cmake)
add_test(NAME fmi2.linear_ldd_resolves
  COMMAND ${CMAKE_COMMAND} -DSO=${SSCM_LINEAR_SO} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_ldd.cmake)

# modelDescription.xml validates against the standard's XSD (kept outside the project).
set(SSCM_FMI2_SCHEMA_DIR ${PROJECT_SOURCE_DIR}/../shared/fmi2-schema CACHE PATH
    "Folder with the FMI 2.0 XML schema (fmi2ModelDescription.xsd)")
find_program(SSCM_XMLLINT xmllint)
if(SSCM_XMLLINT AND EXISTS ${SSCM_FMI2_SCHEMA_DIR}/fmi2ModelDescription.xsd)
  add_test(NAME fmi2.linear_xml_schema
    COMMAND ${SSCM_XMLLINT} --noout --schema ${SSCM_FMI2_SCHEMA_DIR}/fmi2ModelDescription.xsd
            ${SSCM_LINEAR_FMU_DIR}/modelDescription.xml)
else()
  add_test(NAME fmi2.linear_xml_schema
    COMMAND sh -c "echo 'SKIP: needs xmllint (libxml2-utils) and ${SSCM_FMI2_SCHEMA_DIR}/fmi2ModelDescription.xsd (set SSCM_FMI2_SCHEMA_DIR)'; exit 77")
  set_tests_properties(fmi2.linear_xml_schema PROPERTIES SKIP_RETURN_CODE 77)
endif()
