# The FMI 2.0 Co-Simulation importer (zip through libarchive, modelDescription.xml, dlopen); the
# MaterialPoint over it is in coupling/points/.
find_package(LibArchive REQUIRED)  # Debian libarchive-dev
find_package(LibXml2 REQUIRED)  # Debian libxml2-dev
add_library(sscm_importer STATIC
  zip.cpp
  xml.cpp
  model_description.cpp
  fmu.cpp)
target_include_directories(sscm_importer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sscm_importer PUBLIC ${CMAKE_DL_LIBS} PRIVATE LibArchive::LibArchive LibXml2::LibXml2)
