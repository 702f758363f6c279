# Importer tests: zip, XML, Fmu::open refusals and MaterialPoint mocks need no FMU; the
# end-to-end tests need the linear surrogate FMU and are built only where its target exists.
find_package(ZLIB REQUIRED)  # its imported target is per directory; the test copies libz
find_package(LibArchive REQUIRED)  # the tests write their archives with libarchive's writer
add_executable(test_importer
  test_zip.cpp
  test_model_description.cpp
  test_fmu_errors.cpp)
target_link_libraries(test_importer PRIVATE sscm_importer LibArchive::LibArchive GTest::gtest GTest::gtest_main)
target_compile_definitions(test_importer PRIVATE
  SSCM_CMAKE_COMMAND="${CMAKE_COMMAND}"
  SSCM_ZLIB_SO="$<TARGET_FILE:ZLIB::ZLIB>")
gtest_discover_tests(test_importer DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

if(TARGET sscm_linear_fmu)
  add_executable(test_importer_linear_fmu test_fmu_linear.cpp)
  target_link_libraries(test_importer_linear_fmu PRIVATE sscm_points GTest::gtest GTest::gtest_main)
  add_dependencies(test_importer_linear_fmu sscm_linear_fmu)
  target_compile_definitions(test_importer_linear_fmu PRIVATE
    SSCM_LINEAR_FMU="${CMAKE_BINARY_DIR}/fmu/sscm_linear.fmu")
  gtest_discover_tests(test_importer_linear_fmu DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endif()
