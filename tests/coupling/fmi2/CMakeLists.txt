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
