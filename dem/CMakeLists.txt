# The DEM engine, one library per layer (see cmake/layers.cmake for the include rules the build
# checks). Each layer links only the layers below it, so a back-edge fails to link as well as the
# layer check. No PETSc here: only reservoir/ uses it.
#
#   common   byte streams, content hash, parameter definitions; depends on nothing (the FMUs
#            link it, and a surrogate FMU needs no more than the C++ runtime)
#   io       CSV, HDF5, JSON, progress, snapshots, plot scripts
#   core     particles, neighbour search, the engine and its contact-law interface
#   contact  the contact laws (linear, SSCM) and the porosity correlations
#   packing  the sample and its generator
#   rve      the RVE, its protocols and its output layout
#   config   case files: reads them into the typed specs of packing and rve; nothing below
#            includes it
#   bench    the B1 benchmark
add_library(sscm_common STATIC common/parameter.cpp)
target_include_directories(sscm_common PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(sscm_common PUBLIC cxx_std_20)

add_library(sscm_io STATIC io/atomic_file.cpp io/case_reader.cpp io/cpu.cpp io/csv.cpp io/h5.cpp io/plot_script.cpp io/progress.cpp
  io/snapshot.cpp)
target_include_directories(sscm_io PUBLIC ${PROJECT_SOURCE_DIR} ${SSCM_GENERATED_DIR})
target_link_libraries(sscm_io PUBLIC sscm_common fmt::fmt nlohmann_json::nlohmann_json PkgConfig::HDF5S PkgConfig::TOMLPP)
add_dependencies(sscm_io sscm_version)

add_library(sscm_dem_core STATIC core/particles.cpp core/neighbour.cpp core/packing_io.cpp core/worker_governor.cpp)
target_link_libraries(sscm_dem_core PUBLIC sscm_common Eigen3::Eigen OpenMP::OpenMP_CXX)

add_library(sscm_dem_contact STATIC contact/correlations.cpp)
target_link_libraries(sscm_dem_contact PUBLIC sscm_dem_core)

add_library(sscm_dem_packing STATIC packing/generator.cpp packing/sample.cpp)
target_link_libraries(sscm_dem_packing PUBLIC sscm_dem_contact)

add_library(sscm_dem_rve STATIC rve/rve.cpp rve/protocol.cpp rve/output.cpp rve/consolidation_cache.cpp
  rve/microstate.cpp)
add_dependencies(sscm_dem_rve sscm_version)  # output.cpp and the cache key carry the version
target_link_libraries(sscm_dem_rve PUBLIC sscm_dem_packing sscm_io)

add_library(sscm_dem_config STATIC config/sample.cpp config/run_case.cpp)
target_link_libraries(sscm_dem_config PUBLIC sscm_dem_rve PkgConfig::TOMLPP)

add_library(sscm_dem_bench STATIC bench/b1.cpp)
target_link_libraries(sscm_dem_bench PUBLIC sscm_dem_contact)

# Everything above, for the apps and the tests that use the whole engine.
add_library(sscm_dem INTERFACE)
target_link_libraries(sscm_dem INTERFACE sscm_dem_config sscm_dem_bench)

add_executable(sscm-bench apps/sscm_bench.cpp)
target_link_libraries(sscm-bench PRIVATE sscm_dem_bench sscm_dem_rve CLI11::CLI11)

add_executable(sscm-rve apps/sscm_rve.cpp)
target_link_libraries(sscm-rve PRIVATE sscm_dem_config CLI11::CLI11)
# Its plot script, found beside the executable (bin/../share/sscm; dem/io/plot_script.hpp).
sscm_share_file(${PROJECT_SOURCE_DIR}/cases/lab/plot_run.py)
install(TARGETS sscm-rve RUNTIME DESTINATION bin)
