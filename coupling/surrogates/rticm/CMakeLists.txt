# RTiCM (rate-type isotach compaction model, Pruiksma et al. 2015) as a continuum surrogate:
# the plain C++ model (sscm_rticm_core, SUNDIALS CVODE) and its FMU (sscm_rticm.fmu).
#
# SUNDIALS from Debian's libsundials-dev (6.4.1). The static archives are preferred: they are
# built position-independent, so the FMU's shared object carries CVODE inside it and needs no
# libsundials_*.so at run time (an FMU should be self-contained). libsundials_cvode.a already
# holds the serial N_Vector, the dense matrix and the dense linear solver; nvecserial is linked
# after it for builds whose cvode archive does not.
find_path(SSCM_SUNDIALS_INCLUDE_DIR cvode/cvode.h PATHS /usr/include REQUIRED)
find_library(SSCM_SUNDIALS_CVODE_LIB NAMES libsundials_cvode.a sundials_cvode REQUIRED)
find_library(SSCM_SUNDIALS_NVECSERIAL_LIB NAMES libsundials_nvecserial.a sundials_nvecserial REQUIRED)

add_library(sscm_rticm_core STATIC rticm.cpp)
set_target_properties(sscm_rticm_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(sscm_rticm_core PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(sscm_rticm_core SYSTEM PRIVATE ${SSCM_SUNDIALS_INCLUDE_DIR})
target_link_libraries(sscm_rticm_core PUBLIC sscm_common ${SSCM_SUNDIALS_CVODE_LIB} ${SSCM_SUNDIALS_NVECSERIAL_LIB} m)

# The FMU (sscm_add_fmu comes from coupling/fmi2/SscmFmu.cmake).
if(COMMAND sscm_add_fmu)
  sscm_add_fmu(NAME sscm_rticm SOURCES rticm_model.cpp LIBS sscm_rticm_core)
endif()
