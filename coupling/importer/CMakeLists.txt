# The FMI 2.0 Co-Simulation importer (zip, modelDescription.xml, dlopen); the MaterialPoint
# over it is in coupling/points/.
find_package(ZLIB REQUIRED)
add_library(sscm_importer STATIC
  zip.cpp
  xml.cpp
  model_description.cpp
  fmu.cpp)
target_include_directories(sscm_importer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sscm_importer PUBLIC ZLIB::ZLIB ${CMAKE_DL_LIBS})
