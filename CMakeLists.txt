# sscm — reservoir compaction from grain-scale physics.
# One build; every dependency comes from a Debian package (see README.md and .ci/install-deps).
cmake_minimum_required(VERSION 3.25)
project(sscm VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(SSCM_NATIVE "Tune for the building machine (-march=native)" OFF)
add_compile_options(-Wall -Wextra)
# No code reads errno after a math call, and with it set the compiler guards every std::sqrt with a
# domain check and a call into libm: on the contact loop's dependency chains (cases/bench/b1/README.md).
add_compile_options(-fno-math-errno)
# No source-tree path in a binary: __FILE__ (PETSc's error macros, assertions) relative to the
# repository root, so a build runs the same wherever it and the sources lie.
add_compile_options(-fmacro-prefix-map=${PROJECT_SOURCE_DIR}/=)
# No fused multiply-adds: GCC would contract the SSCM law's scalar and two-lane paths
# (dem/core/double2.hpp) differently, and their results must agree bitwise (test_sscm's
# SscmBlock.EvaluateBlockIsEvaluateBitwise fails with contraction on, checked with -march=native).
# Plain x86-64 has no FMA, so this changes nothing there; it matters with SSCM_NATIVE and on targets
# where FMA is part of the base instruction set (aarch64).
add_compile_options(-ffp-contract=off)
if(SSCM_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # Debian nlohmann-json3-dev: summary.json files
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
# The serial HDF5 flavour: the DEM side has no MPI (PETSc's column solver brings its own).
pkg_check_modules(HDF5S REQUIRED IMPORTED_TARGET hdf5-serial)
find_package(CLI11 CONFIG QUIET)
if(NOT CLI11_FOUND)
  if(NOT EXISTS /usr/include/CLI/CLI.hpp)
    message(FATAL_ERROR "CLI11 not found: install the Debian package libcli11-dev")
  endif()
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
endif()

# Version string compiled into every output file: generated/sscm_version.hpp, rewritten at every
# build when `git describe` changes (cmake/sscm_version.cmake). Targets that use it depend on
# sscm_version and add SSCM_GENERATED_DIR to their include path.
set(SSCM_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
add_custom_target(sscm_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${SSCM_GENERATED_DIR}/sscm_version.hpp
          -P ${CMAKE_SOURCE_DIR}/cmake/sscm_version.cmake
  BYPRODUCTS ${SSCM_GENERATED_DIR}/sscm_version.hpp
  COMMENT "sscm version header" VERBATIM)

# Data files the executables find beside themselves, at bin/../share/sscm
# (dem/io/plot_script.hpp): copied into the build tree at configure time (and again whenever the
# source changes) and installed with the binaries, so a build or an installation that is moved
# elsewhere keeps them. Nothing in a binary points into the source tree.
set(SSCM_SHARE_DIR ${CMAKE_BINARY_DIR}/share/sscm)
function(sscm_share_file source)
  get_filename_component(name ${source} NAME)
  configure_file(${source} ${SSCM_SHARE_DIR}/${name} COPYONLY)
  install(FILES ${source} DESTINATION share/sscm)
endfunction()

add_subdirectory(dem)
add_subdirectory(coupling)
add_subdirectory(reservoir)

# The layer check (cmake/layers.cmake): every project #include obeys the layer graph, or the
# build fails naming the file and line. Reruns whenever a source file changes.
file(GLOB_RECURSE SSCM_LAYERED_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/dem/*.hpp ${PROJECT_SOURCE_DIR}/dem/*.cpp ${PROJECT_SOURCE_DIR}/dem/*.h
  ${PROJECT_SOURCE_DIR}/coupling/*.hpp ${PROJECT_SOURCE_DIR}/coupling/*.cpp ${PROJECT_SOURCE_DIR}/coupling/*.h
  ${PROJECT_SOURCE_DIR}/reservoir/*.hpp ${PROJECT_SOURCE_DIR}/reservoir/*.cpp ${PROJECT_SOURCE_DIR}/reservoir/*.h)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/layers.ok
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DSTAMP=${CMAKE_BINARY_DIR}/layers.ok
          -P ${PROJECT_SOURCE_DIR}/cmake/layers.cmake
  DEPENDS ${SSCM_LAYERED_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/layers.cmake
  COMMENT "layer check (cmake/layers.cmake)" VERBATIM)
add_custom_target(sscm_layer_check ALL DEPENDS ${CMAKE_BINARY_DIR}/layers.ok)

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
