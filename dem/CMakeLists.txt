# The DEM engine library and its apps. No PETSc here (DESIGN.md).
add_library(sscm_dem STATIC
  core/particles.cpp
  core/neighbour.cpp
  core/packing_io.cpp
  core/parameter.cpp
  bench/b1.cpp
  config/reader.cpp
  config/sample.cpp
  io/csv.cpp
  io/h5.cpp
  io/plot_script.cpp
  io/progress.cpp
  io/snapshot.cpp
  packing/generator.cpp
  packing/sample.cpp
  contact/correlations.cpp
  config/run_case.cpp
  rve/rve.cpp
  rve/protocol.cpp
  rve/output.cpp
)
target_include_directories(sscm_dem PUBLIC ${PROJECT_SOURCE_DIR} ${SSCM_GENERATED_DIR})
target_link_libraries(sscm_dem PUBLIC Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json PkgConfig::TOMLPP
                                      PkgConfig::HDF5S OpenMP::OpenMP_CXX)
add_dependencies(sscm_dem sscm_version)

add_executable(sscm-bench apps/sscm_bench.cpp)
target_link_libraries(sscm-bench PRIVATE sscm_dem CLI11::CLI11)

add_executable(sscm-rve apps/sscm_rve.cpp)
target_link_libraries(sscm-rve PRIVATE sscm_dem CLI11::CLI11)
# Its plot script, found beside the executable (bin/../share/sscm; dem/io/plot_script.hpp).
sscm_share_file(${PROJECT_SOURCE_DIR}/cases/lab/plot_run.py)
install(TARGETS sscm-rve RUNTIME DESTINATION bin)
