# sscm_add_fmu(): builds one FMI 2.0 Co-Simulation FMU from a model source (coupling/fmi2/
# model.hpp) and the shared glue. Included from coupling/CMakeLists.txt before the FMU folders.
#
#   sscm_add_fmu(NAME <modelIdentifier>
#                SOURCES <model sources...>      # define sscm_fmu_model_info / sscm_fmu_make_model
#                [LIBS <libraries...>]           # linked PRIVATE (static PIC or system shared)
#                [RESOURCES <files...>])         # copied into resources/ of the archive
#
# Targets:  <id>_model (OBJECT: the model sources, compiled once), <id> (SHARED, file <id>.so,
#           exports exactly the 34 fmi2* functions), <id>_xml (writes modelDescription.xml),
#           <id>_fmu (ALL: assembles and zips the FMU).
# Outputs:  ${CMAKE_BINARY_DIR}/fmu/<id>/{modelDescription.xml,binaries/linux64/<id>.so,resources/}
#           ${CMAKE_BINARY_DIR}/fmu/<id>.fmu
#           also as properties SSCM_FMU_DIR, SSCM_FMU_FILE, SSCM_FMU_XML, SSCM_FMU_SO of <id>_fmu.
set(SSCM_FMI2_DIR ${CMAKE_CURRENT_LIST_DIR} CACHE INTERNAL "coupling/fmi2 source folder")

function(sscm_add_fmu)
  cmake_parse_arguments(PARSE_ARGV 0 FMU "" "NAME" "SOURCES;LIBS;RESOURCES")
  if(NOT FMU_NAME OR NOT FMU_SOURCES)
    message(FATAL_ERROR "sscm_add_fmu: NAME and SOURCES are required")
  endif()
  if(FMU_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "sscm_add_fmu(${FMU_NAME}): unknown arguments ${FMU_UNPARSED_ARGUMENTS}")
  endif()
  set(id ${FMU_NAME})
  set(fmu_dir ${CMAKE_BINARY_DIR}/fmu/${id})
  set(fmu_file ${CMAKE_BINARY_DIR}/fmu/${id}.fmu)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/fmu)

  # The model, compiled once for both the shared object and the XML tool.
  add_library(${id}_model OBJECT ${FMU_SOURCES})
  target_link_libraries(${id}_model PUBLIC sscm_fmi2_model ${FMU_LIBS})
  set_target_properties(${id}_model PROPERTIES POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden C_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

  # Only fmi2* leaves the shared object (anonymous version node: no symbol versions).
  set(version_script ${CMAKE_CURRENT_BINARY_DIR}/${id}.map)
  file(WRITE ${version_script} "{\n  global: fmi2*;\n  local: *;\n};\n")

  add_library(${id} SHARED ${SSCM_FMI2_DIR}/fmu_glue.cpp)
  target_link_libraries(${id} PRIVATE ${id}_model sscm_fmi2_model ${FMU_LIBS})
  set_target_properties(${id} PROPERTIES
    PREFIX "" OUTPUT_NAME ${id} SUFFIX ".so"
    CXX_VISIBILITY_PRESET hidden C_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
    BUILD_WITH_INSTALL_RPATH ON INSTALL_RPATH "$ORIGIN"
    LINK_DEPENDS ${version_script})
  # -z nodelete: an importer's dlclose leaves the FMU mapped. The OpenMP runtime it brings keeps
  # its worker threads after an instance is freed; were the FMU and that runtime unmapped, those
  # threads would crash an importer that has no OpenMP of its own (tests/coupling: fmu_run.*).
  target_link_options(${id} PRIVATE "LINKER:--version-script=${version_script}" "LINKER:--no-undefined"
    "LINKER:--exclude-libs,ALL" "LINKER:-z,nodelete")

  add_executable(${id}_xml ${SSCM_FMI2_DIR}/fmu_xml_main.cpp)
  target_link_libraries(${id}_xml PRIVATE ${id}_model sscm_fmi2_model ${FMU_LIBS})

  set(resource_copies "")
  foreach(r IN LISTS FMU_RESOURCES)
    get_filename_component(rabs ${r} ABSOLUTE BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
    list(APPEND resource_copies COMMAND ${CMAKE_COMMAND} -E copy ${rabs} ${fmu_dir}/resources/)
    list(APPEND resource_deps ${rabs})
  endforeach()

  add_custom_command(
    OUTPUT ${fmu_file} ${fmu_dir}/modelDescription.xml ${fmu_dir}/binaries/linux64/${id}.so
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${fmu_dir}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${fmu_dir}/binaries/linux64 ${fmu_dir}/resources
    COMMAND $<TARGET_FILE:${id}_xml> ${fmu_dir}/modelDescription.xml
    COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:${id}> ${fmu_dir}/binaries/linux64/${id}.so
    ${resource_copies}
    COMMAND ${CMAKE_COMMAND} -E rm -f ${fmu_file}
    # Entries relative to the FMU folder: modelDescription.xml at the archive root.
    COMMAND ${CMAKE_COMMAND} -E chdir ${fmu_dir}
            ${CMAKE_COMMAND} -E tar cf ${fmu_file} --format=zip modelDescription.xml binaries resources
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/fmu
    DEPENDS ${id} ${id}_xml ${resource_deps}
    COMMENT "Packaging FMU ${id}.fmu"
    VERBATIM)
  add_custom_target(${id}_fmu ALL DEPENDS ${fmu_file})
  set_target_properties(${id}_fmu PROPERTIES SSCM_FMU_DIR ${fmu_dir} SSCM_FMU_FILE ${fmu_file}
    SSCM_FMU_XML ${fmu_dir}/modelDescription.xml SSCM_FMU_SO ${fmu_dir}/binaries/linux64/${id}.so)
endfunction()
