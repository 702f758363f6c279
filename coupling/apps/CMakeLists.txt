# sscm-fmu-run: a short FMI 2.0 master over the importer.
add_executable(sscm-fmu-run sscm_fmu_run.cpp)
target_link_libraries(sscm-fmu-run PRIVATE sscm_importer fmt::fmt CLI11::CLI11)
