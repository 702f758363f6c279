// Fmu::open refusals that need no working FMU: unpacked folders and .fmu archives crafted here
// with a modelDescription.xml and, for the missing-functions and flipped-binary cases, a shared
// object that is not an FMU (zlib's).
#include <gtest/gtest.h>

#include "coupling/importer/fmu.hpp"
#include "helpers.hpp"
#include "zip_writer.hpp"

namespace sscm::importer::test {
namespace {

namespace fs = std::filesystem;

const std::string cs_description =
    "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"fake\" guid=\"{0}\">"
    "<CoSimulation modelIdentifier=\"fake\" canGetAndSetFMUstate=\"true\"/></fmiModelDescription>";

void expect_fmu_error(const fs::path& path, std::initializer_list<std::string> needles) {
  try {
    Fmu::open(path);
    ADD_FAILURE() << "no FmuError for " << path;
  } catch (const FmuError& e) {
    for (const auto& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
  }
}

TEST(FmuOpen, NoSuchPath) { expect_fmu_error("/nonexistent/x.fmu", {"no FMU at", "/nonexistent/x.fmu"}); }

TEST(FmuOpen, FolderWithoutModelDescription) {
  ScratchDir dir;
  expect_fmu_error(dir.path(), {"no modelDescription.xml"});
}

TEST(FmuOpen, ModelExchangeOnlyIsRefused) {
  ScratchDir dir;
  write_text(dir / "modelDescription.xml",
             "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"me\" guid=\"g\">"
             "<ModelExchange modelIdentifier=\"me\"/></fmiModelDescription>");
  expect_fmu_error(dir.path(), {"'me'", "no CoSimulation element"});
}

TEST(FmuOpen, MissingLinuxBinaryListsPlatforms) {
  ScratchDir dir;
  write_text(dir / "modelDescription.xml", cs_description);
  write_text(dir / "binaries/win64/fake.dll", "MZ");
  expect_fmu_error(dir.path(), {"binaries/linux64/fake.so", "win64"});
}

TEST(FmuOpen, LibraryWithoutFmiFunctionsNamesThem) {
  ScratchDir dir;
  write_text(dir / "modelDescription.xml", cs_description);
  fs::create_directories(dir / "binaries/linux64");
  fs::copy_file(SSCM_ZLIB_SO, dir / "binaries/linux64/fake.so");
  expect_fmu_error(
      dir.path(), {"lacks FMI 2.0 function(s)", "fmi2GetTypesPlatform", "fmi2DoStep", "fmi2GetStringStatus"});
}

TEST(FmuOpen, BrokenSharedObjectReportsDlerror) {
  ScratchDir dir;
  write_text(dir / "modelDescription.xml", cs_description);
  write_text(dir / "binaries/linux64/fake.so", "not an ELF file");
  expect_fmu_error(dir.path(), {"dlopen", "fake.so"});
}

TEST(FmuOpen, CorruptArchiveIsAZipError) {
  ScratchDir dir;
  write_text(dir / "bad.fmu", "PK not really");
  EXPECT_THROW(Fmu::open(dir / "bad.fmu"), ZipError);
}

// An .fmu whose binary has flipped bytes is refused by the CRC-32 check before the library is
// written or loaded (a reference importer crashed inside the dynamic loader on such a file). The
// same archive intact gets as far as dlopen and the missing FMI functions.
TEST(FmuOpen, FlippedBytesInTheBinaryAreRefusedBeforeLoading) {
  ScratchDir dir;
  const std::string so = read_text(SSCM_ZLIB_SO);
  ASSERT_GT(so.size(), 10000u);
  const std::string good =
      write_zip({{"modelDescription.xml", cs_description}, {"binaries/linux64/fake.so", so}});
  write_text(dir / "good.fmu", good);
  expect_fmu_error(dir / "good.fmu", {"lacks FMI 2.0 function(s)", "fmi2DoStep"});

  std::string bad = good;
  const EntryLayout binary = locate(bad, "binaries/linux64/fake.so");
  for (std::size_t at = binary.compressed_size / 2; at < binary.compressed_size / 2 + 8; ++at)
    bad[binary.data + at] = static_cast<char>(bad[binary.data + at] ^ 0x5A);
  write_text(dir / "bad.fmu", bad);
  try {
    Fmu::open(dir / "bad.fmu");
    ADD_FAILURE() << "no ZipError";
  } catch (const ZipError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.fmu"), std::string::npos) << what;
    EXPECT_NE(what.find("binaries/linux64/fake.so"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace sscm::importer::test
