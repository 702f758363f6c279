# sscm-fmu-run: a short FMI 2.0 master over the importer.
add_executable(sscm-fmu-run sscm_fmu_run.cpp)
target_link_libraries(sscm-fmu-run PRIVATE sscm_points sscm_io fmt::fmt CLI11::CLI11)

# sscm-point-bench: per-call cost of a material point in process and through its FMU (not a test).
add_executable(sscm-point-bench sscm_point_bench.cpp)
target_link_libraries(sscm-point-bench PRIVATE sscm_points fmt::fmt CLI11::CLI11)
foreach(fmu sscm_linear_fmu sscm_rticm_fmu sscm_rve_fmu)
  if(TARGET ${fmu})
    add_dependencies(sscm-point-bench ${fmu})
  endif()
endforeach()
