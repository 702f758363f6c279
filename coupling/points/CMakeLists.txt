# The MaterialPoint interface (coupling/material_point.hpp) and its implementations:
# sscm_point_core  the base (memo, commit, checkpoint framing) and the mock;
# sscm_points      the FMU path (through the importer), the in-process linear, RTiCM and RVE
#                  points, the factory that builds any of them from a spec, and PointSet.
add_library(sscm_point_core STATIC material_point.cpp)
target_include_directories(sscm_point_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(sscm_point_core PUBLIC cxx_std_20)
target_link_libraries(sscm_point_core PUBLIC sscm_common)

find_package(Threads REQUIRED)
add_library(sscm_points STATIC fmu_point.cpp in_process.cpp factory.cpp point_set.cpp)
target_link_libraries(sscm_points PUBLIC sscm_point_core sscm_importer sscm_rticm_core sscm_rve_point fmt::fmt
                                         Threads::Threads)
