// Build-time tool, linked with one FMU's model source: writes that FMU's modelDescription.xml
// to the path in argv[1] (used by sscm_add_fmu in SscmFmu.cmake).
#include <cstdio>
#include <exception>
#include <fstream>

#include "coupling/fmi2/xml_writer.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <output modelDescription.xml>\n", argv[0]);
    return 2;
  }
  try {
    const std::string xml = sscm::fmi::model_description_xml(sscm_fmu_model_info());
    std::ofstream out(argv[1], std::ios::binary);
    out << xml;
    out.close();
    if (!out) {
      std::fprintf(stderr, "%s: cannot write %s\n", argv[0], argv[1]);
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
  return 0;
}
