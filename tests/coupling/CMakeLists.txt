# Tests of coupling/: FMU conformance, surrogates, importer, RVE FMU.

# The schema checks need a folder with the standard's XSD for modelDescription.xml, given by
# SSCM_FMI2_SCHEMA_DIR; the project does not ship it, and without it they are reported as skipped.
set(SSCM_FMI2_SCHEMA_DIR ${PROJECT_SOURCE_DIR}/../shared/fmi2-schema CACHE PATH
    "Folder with the FMI 2.0 XML schema (fmi2ModelDescription.xsd)")
find_program(SSCM_XMLLINT xmllint)
add_subdirectory(fmi2)
add_subdirectory(rticm)
add_subdirectory(importer)
add_subdirectory(rve_fmu)
add_subdirectory(points)

# Packaging checks of every FMU: exactly the 34 fmi2 functions exported and nothing else, the
# archive layout, every dependency of the .so resolvable, the XML valid against the XSD (SKIP
# with a message when xmllint or the schema folder is missing).
foreach(id sscm_linear sscm_rve sscm_rticm)
  if(NOT TARGET ${id}_fmu)
    continue()
  endif()
  get_target_property(so ${id}_fmu SSCM_FMU_SO)
  get_target_property(xml ${id}_fmu SSCM_FMU_XML)
  get_target_property(file ${id}_fmu SSCM_FMU_FILE)
  set(scripts ${CMAKE_CURRENT_SOURCE_DIR}/fmi2)
  add_test(NAME fmi2.${id}_exports_only_fmi2
    COMMAND ${CMAKE_COMMAND} -DSO=${so} -DNM=${CMAKE_NM} -P ${scripts}/check_exports.cmake)
  add_test(NAME fmi2.${id}_archive_layout
    COMMAND ${CMAKE_COMMAND} -DFMU=${file} -DID=${id} -P ${scripts}/check_archive.cmake)
  add_test(NAME fmi2.${id}_ldd_resolves COMMAND ${CMAKE_COMMAND} -DSO=${so} -P ${scripts}/check_ldd.cmake)
  if(SSCM_XMLLINT AND EXISTS ${SSCM_FMI2_SCHEMA_DIR}/fmi2ModelDescription.xsd)
    add_test(NAME fmi2.${id}_xml_schema
      COMMAND ${SSCM_XMLLINT} --noout --schema ${SSCM_FMI2_SCHEMA_DIR}/fmi2ModelDescription.xsd ${xml})
  else()
    add_test(NAME fmi2.${id}_xml_schema
      COMMAND sh -c "echo 'SKIP: needs xmllint (libxml2-utils) and ${SSCM_FMI2_SCHEMA_DIR}/fmi2ModelDescription.xsd (set SSCM_FMI2_SCHEMA_DIR)'; exit 77")
    set_tests_properties(fmi2.${id}_xml_schema PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endforeach()

# sscm-fmu-run, the short master: the linear FMU through one step gives the closed form
# sigma_zz = 35 + eps / C_m = 35 + 1e-3 / 2e-4 = 40 MPa; a parameter the FMU lacks is one clear
# line naming it and the FMU's parameters, with exit status 1.
if(TARGET sscm_linear_fmu)
  get_target_property(linear_fmu_file sscm_linear_fmu SSCM_FMU_FILE)
  add_test(NAME fmu_run.linear_closed_form
    COMMAND sscm-fmu-run ${linear_fmu_file} --eps 1e-3 --set C_m_per_MPa=2e-4
            --out ${CMAKE_CURRENT_BINARY_DIR}/fmu_run_linear.csv)
  set_tests_properties(fmu_run.linear_closed_form PROPERTIES PASS_REGULAR_EXPRESSION "sigma_zz = 40.0000 MPa")
  add_test(NAME fmu_run.unknown_parameter_named
    COMMAND sscm-fmu-run ${linear_fmu_file} --eps 1e-3 --set C_m=2e-4 --out ${CMAKE_CURRENT_BINARY_DIR}/fmu_run_bad.csv)
  set_tests_properties(fmu_run.unknown_parameter_named PROPERTIES
    PASS_REGULAR_EXPRESSION "C_m is not a parameter of sscm_linear \\(parameters: porosity, C_m_per_MPa")
  add_test(NAME fmu_run.unknown_parameter_exit_status
    COMMAND sscm-fmu-run ${linear_fmu_file} --eps 1e-3 --set C_m=2e-4 --out ${CMAKE_CURRENT_BINARY_DIR}/fmu_run_bad.csv)
  set_tests_properties(fmu_run.unknown_parameter_exit_status PROPERTIES WILL_FAIL TRUE)
  # Targets from a CSV (dem::io::read_csv, column eps_zz): the second is 35 + 2e-3 / 2e-4 = 45 MPa;
  # a target that is not a number is refused with a line naming the option and the item.
  add_test(NAME fmu_run.eps_file_closed_form
    COMMAND sscm-fmu-run ${linear_fmu_file} --eps-file ${CMAKE_CURRENT_SOURCE_DIR}/fmu_run_targets.csv
            --set C_m_per_MPa=2e-4 --out ${CMAKE_CURRENT_BINARY_DIR}/fmu_run_file.csv)
  set_tests_properties(fmu_run.eps_file_closed_form PROPERTIES PASS_REGULAR_EXPRESSION "\\[2/2\\].*sigma_zz = 45.0000 MPa")
  add_test(NAME fmu_run.bad_eps_named
    COMMAND sscm-fmu-run ${linear_fmu_file} --eps 1e-3,abc --out ${CMAKE_CURRENT_BINARY_DIR}/fmu_run_bad_eps.csv)
  set_tests_properties(fmu_run.bad_eps_named PROPERTIES PASS_REGULAR_EXPRESSION "--eps: 'abc' is not a finite number")
endif()

# An importer without OpenMP of its own (sscm-fmu-run) that steps the RVE FMU on two threads and
# unloads it exits normally: the FMU is linked not to be unloaded, because the OpenMP runtime it
# brings keeps worker threads that outlive the instance (unloaded, they crash the importer).
if(TARGET sscm_rve_fmu)
  get_target_property(rve_fmu_file sscm_rve_fmu SSCM_FMU_FILE)
  add_test(NAME fmu_run.rve_two_threads_unloads
    COMMAND sscm-fmu-run ${rve_fmu_file} --eps 1e-4 --set threads=2 --set size_factor=0.3 --set sigma_v0_MPa=10
            --set sigma_h0_MPa=6 --set use_cache=0 --out ${CMAKE_CURRENT_BINARY_DIR}/fmu_run_rve_threads.csv)
endif()
