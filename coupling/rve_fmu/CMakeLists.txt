# The RVE as a strain-driven material point (sscm_rve_point: a MaterialPoint, no FMI) and the
# sscm_rve FMU.
# default_case.toml is compiled in (as bytes, regenerated when the file changes) and packed as
# the FMU's resources/default_case.toml.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/default_case.toml _sscm_case_hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," _sscm_case_bytes "${_sscm_case_hex}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/default_case.inc "${_sscm_case_bytes}0x00\n")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS default_case.toml)

add_library(sscm_rve_point STATIC rve_point.cpp)
target_include_directories(sscm_rve_point PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(sscm_rve_point PUBLIC sscm_dem_config sscm_point_core)

if(COMMAND sscm_add_fmu)
  sscm_add_fmu(NAME sscm_rve SOURCES rve_fmu.cpp LIBS sscm_rve_point
               RESOURCES ${CMAKE_CURRENT_SOURCE_DIR}/default_case.toml)
endif()

# sscm-keys: cases/KEYS.md from the settings tables (a CTest entry checks the file is current).
add_executable(sscm-keys keys_main.cpp)
target_link_libraries(sscm-keys PRIVATE sscm_rve_point)
