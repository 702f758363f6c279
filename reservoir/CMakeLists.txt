# The PETSc column solver (reservoir/): geometry, schedule, case file, SNES over the material
# points, outputs; and the app sscm-column. PETSc (and with it MPI) from Debian's petsc-dev.
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
find_package(MPI REQUIRED COMPONENTS C CXX)

add_library(sscm_reservoir STATIC schedule.cpp column_case.cpp column.cpp exchange.cpp column_problem.cpp
            newton_solver.cpp decoupled_solver.cpp petsc_error.cpp petsc_options.cpp step_record.cpp
            content_hash.cpp checkpoint.cpp column_output.cpp solver.cpp)
target_include_directories(sscm_reservoir PUBLIC ${PROJECT_SOURCE_DIR} ${SSCM_GENERATED_DIR})
target_link_libraries(sscm_reservoir PUBLIC sscm_points sscm_io PkgConfig::PETSC MPI::MPI_C MPI::MPI_CXX fmt::fmt)
add_dependencies(sscm_reservoir sscm_version)

add_executable(sscm-column apps/sscm_column.cpp)
target_link_libraries(sscm-column PRIVATE sscm_reservoir CLI11::CLI11)
# Its plot script, found beside the executable (bin/../share/sscm; dem/io/plot_script.hpp).
sscm_share_file(${CMAKE_CURRENT_SOURCE_DIR}/plot_column.py)
install(TARGETS sscm-column RUNTIME DESTINATION bin)
# A study tool: one DEM point of a column checkpoint, stepped and watched (cases/study/point/).
add_executable(sscm-point-hold apps/sscm_point_hold.cpp)
target_link_libraries(sscm-point-hold PRIVATE sscm_reservoir CLI11::CLI11)
