# FMI 2.0 Co-Simulation: the glue every FMU shares, the FMUs (the RVE and two continuum
# surrogates), and the importer with the MaterialPoint interface the column solver uses.
# Physics stays in dem/: the models here only map FMI variables to calls of it.
include(${CMAKE_CURRENT_SOURCE_DIR}/fmi2/SscmFmu.cmake)  # sscm_add_fmu()
add_subdirectory(fmi2)                # sscm_fmi2_model library, XML generator
add_subdirectory(surrogates/linear)   # sscm_linear.fmu
add_subdirectory(surrogates/rticm)    # sscm_rticm.fmu (SUNDIALS CVODE)
add_subdirectory(importer)            # sscm_importer library (zip, XML, dlopen, MaterialPoint)
add_subdirectory(rve_fmu)             # sscm_rve.fmu
add_subdirectory(points)              # MaterialPoint implementations, factory, PointSet
add_subdirectory(apps)                # sscm-fmu-run
