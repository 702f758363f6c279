# The MaterialPoint implementations (coupling/points/): the contract through the mock, the
# in-process continuum points against their closed forms and their FMUs, PointSet threads, and
# the RVE both ways on a small sample. The FMU paths come in as compile definitions.
if(NOT (TARGET sscm_linear_fmu AND TARGET sscm_rticm_fmu AND TARGET sscm_rve_fmu))
  return()
endif()
add_executable(test_points
  test_material_point.cpp
  test_in_process.cpp
  test_rve_points.cpp
  test_factory.cpp)
target_link_libraries(test_points PRIVATE sscm_points GTest::gtest GTest::gtest_main)
target_compile_definitions(test_points PRIVATE
  SSCM_LINEAR_FMU="${CMAKE_BINARY_DIR}/fmu/sscm_linear.fmu"
  SSCM_RTICM_FMU="${CMAKE_BINARY_DIR}/fmu/sscm_rticm.fmu"
  SSCM_RVE_FMU="${CMAKE_BINARY_DIR}/fmu/sscm_rve.fmu")
add_dependencies(test_points sscm_linear_fmu sscm_rticm_fmu sscm_rve_fmu)
# The RVE tests consolidate the small sample once per build and share it through this cache
# (in process and through the FMU alike), never the user's ~/.cache.
gtest_discover_tests(test_points DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 600 ENVIRONMENT "SSCM_RVE_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/rve_cache")
