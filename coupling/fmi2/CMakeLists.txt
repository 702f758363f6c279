# The FMI 2.0 glue shared by every sscm FMU: sscm_fmi2_model (Values, guid, XML writer) here;
# fmu_glue.cpp and fmu_xml_main.cpp are compiled into each FMU by sscm_add_fmu() (SscmFmu.cmake,
# included from coupling/CMakeLists.txt so sibling folders can call it).
add_library(sscm_fmi2_model STATIC fmu_model.cpp xml_writer.cpp)
target_include_directories(sscm_fmi2_model PUBLIC ${PROJECT_SOURCE_DIR} ${SSCM_GENERATED_DIR})
target_compile_features(sscm_fmi2_model PUBLIC cxx_std_20)
target_link_libraries(sscm_fmi2_model PUBLIC sscm_common)  # byte streams, hash; nothing else of dem/
add_dependencies(sscm_fmi2_model sscm_version)  # generated/sscm_version.hpp
set_target_properties(sscm_fmi2_model PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
