// Zip reader: round trip against archives written by `cmake -E tar cf x.zip --format=zip`
// (libarchive: deflated entries, data descriptors), and archives crafted here byte by byte
// (APPNOTE.TXT 4.3) to hit each refusal: CRC mismatch, truncation, unsafe names, unsupported
// methods, zip64.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <optional>
#include <random>

#include "coupling/importer/zip.hpp"
#include "helpers.hpp"

namespace sscm::importer::test {
namespace {

namespace fs = std::filesystem;

// --- crafting archives ----------------------------------------------------------------------

struct CraftedEntry {
  CraftedEntry(std::string name_, std::string data_, std::uint16_t method_ = 0,
               std::optional<std::uint32_t> crc_ = std::nullopt,
               std::optional<std::uint32_t> size_field_ = std::nullopt)
      : name(std::move(name_)), data(std::move(data_)), method(method_), crc(crc_), size_field(size_field_) {}
  std::string name;
  std::string data;
  std::uint16_t method = 0;                 // 0 stored, 8 deflated here, others: data as given
  std::optional<std::uint32_t> crc;         // override the CRC-32 (central and local)
  std::optional<std::uint32_t> size_field;  // override both size fields (zip64 marker)
};

void put16(std::string& s, std::uint32_t v) {
  s += static_cast<char>(v & 0xFF);
  s += static_cast<char>((v >> 8) & 0xFF);
}
void put32(std::string& s, std::uint32_t v) {
  put16(s, v & 0xFFFF);
  put16(s, v >> 16);
}

std::string raw_deflate(const std::string& data) {
  z_stream zs{};
  EXPECT_EQ(deflateInit2(&zs, 9, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY), Z_OK);
  std::string out(deflateBound(&zs, static_cast<uLong>(data.size())), '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

std::string craft_zip(const std::vector<CraftedEntry>& entries) {
  std::string file, central;
  for (const CraftedEntry& e : entries) {
    const std::string payload = e.method == 8 ? raw_deflate(e.data) : e.data;
    const auto crc = e.crc.value_or(static_cast<std::uint32_t>(
        crc32(0, reinterpret_cast<const Bytef*>(e.data.data()), static_cast<uInt>(e.data.size()))));
    const auto csize = e.size_field.value_or(static_cast<std::uint32_t>(payload.size()));
    const auto usize = e.size_field.value_or(static_cast<std::uint32_t>(e.data.size()));
    const auto offset = static_cast<std::uint32_t>(file.size());
    put32(file, 0x04034b50);
    put16(file, 20);  // version needed
    put16(file, 0);   // flags
    put16(file, e.method);
    put16(file, 0);  // time
    put16(file, 0);  // date
    put32(file, crc);
    put32(file, csize);
    put32(file, usize);
    put16(file, static_cast<std::uint32_t>(e.name.size()));
    put16(file, 0);  // extra
    file += e.name;
    file += payload;

    put32(central, 0x02014b50);
    put16(central, (3u << 8) | 20u);  // made by Unix
    put16(central, 20);
    put16(central, 0);
    put16(central, e.method);
    put16(central, 0);
    put16(central, 0);
    put32(central, crc);
    put32(central, csize);
    put32(central, usize);
    put16(central, static_cast<std::uint32_t>(e.name.size()));
    put16(central, 0);  // extra
    put16(central, 0);  // comment
    put16(central, 0);  // disk
    put16(central, 0);  // internal attributes
    put32(central, (e.name.back() == '/' ? 0040755u : 0100644u) << 16);
    put32(central, offset);
    central += e.name;
  }
  const auto cd_offset = static_cast<std::uint32_t>(file.size());
  file += central;
  put32(file, 0x06054b50);
  put16(file, 0);
  put16(file, 0);
  put16(file, static_cast<std::uint32_t>(entries.size()));
  put16(file, static_cast<std::uint32_t>(entries.size()));
  put32(file, static_cast<std::uint32_t>(central.size()));
  put32(file, cd_offset);
  put16(file, 0);
  return file;
}

// Expects ZipError whose message contains every one of `needles`.
template <class F>
void expect_zip_error(F&& f, std::initializer_list<std::string> needles) {
  try {
    f();
    ADD_FAILURE() << "no ZipError thrown";
  } catch (const ZipError& e) {
    for (const auto& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
  }
}

// --- archives from cmake -E tar ---------------------------------------------------------------

TEST(Zip, RoundTripWithCmakeTar) {
  ScratchDir dir;
  const fs::path src = dir / "src";
  // A compressible text, incompressible random bytes, an empty file, a nested path.
  std::string text;
  for (int i = 0; i < 2000; ++i) text += "line " + std::to_string(i) + ": porosity 0.215 &\n";
  std::string noise(70000, '\0');
  std::mt19937 rng(42);
  for (char& c : noise) c = static_cast<char>(rng() & 0xFF);
  write_text(src / "modelDescription.xml", text);
  write_text(src / "binaries/linux64/model.so", noise);
  write_text(src / "resources/empty.txt", "");
  fs::create_directories(src / "documentation");
  const fs::path archive = dir / "x.zip";
  const std::string command = "cd '" + src.string() + "' && '" SSCM_CMAKE_COMMAND "' -E tar cf '" +
                              archive.string() +
                              "' --format=zip modelDescription.xml binaries resources documentation";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;

  const ZipArchive zip(archive);
  const ZipEntry* xml = zip.find("modelDescription.xml");
  ASSERT_NE(xml, nullptr);
  EXPECT_EQ(xml->method, 8) << "libarchive deflates by default";
  EXPECT_LT(xml->compressed_size, xml->size);
  EXPECT_EQ(to_string(zip.read(*xml)), text);

  const fs::path out = dir / "out";
  zip.extract_all(out);
  EXPECT_EQ(read_text(out / "modelDescription.xml"), text);
  EXPECT_EQ(read_text(out / "binaries/linux64/model.so"), noise);
  EXPECT_TRUE(fs::is_regular_file(out / "resources/empty.txt"));
  EXPECT_EQ(fs::file_size(out / "resources/empty.txt"), 0u);
  EXPECT_TRUE(fs::is_directory(out / "documentation"));
}

TEST(Zip, CorruptCrcInCmakeArchiveIsDetected) {
  ScratchDir dir;
  write_text(dir / "src/a.txt", std::string(5000, 'a') + "b");
  const fs::path archive = dir / "x.zip";
  const std::string command = "cd '" + (dir / "src").string() + "' && '" SSCM_CMAKE_COMMAND "' -E tar cf '" +
                              archive.string() + "' --format=zip a.txt";
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::string bytes = read_text(archive);
  // Flip one bit of the CRC-32 in the central directory header (offset 16 from its signature).
  const std::size_t central = bytes.find(std::string("PK\x01\x02", 4));
  ASSERT_NE(central, std::string::npos);
  bytes[central + 16] = static_cast<char>(bytes[central + 16] ^ 0x01);
  write_text(archive, bytes);
  const ZipArchive zip(archive);
  expect_zip_error([&] { zip.read(zip.entries().at(0)); }, {"a.txt", "CRC-32 mismatch"});
  expect_zip_error([&] { zip.extract_all(dir / "out"); }, {"a.txt", "CRC-32"});
}

// --- crafted archives -------------------------------------------------------------------------

TEST(Zip, CraftedStoredAndDeflatedEntriesReadBack) {
  ScratchDir dir;
  const std::string poem = "Compaction follows the stress path; the grains remember.\n";
  write_text(
      dir / "c.zip",
      craft_zip({{"dir/", ""}, {"dir/stored.txt", poem, 0}, {"dir/deflated.txt", poem + poem + poem, 8}}));
  const ZipArchive zip(dir / "c.zip");
  ASSERT_EQ(zip.entries().size(), 3u);
  EXPECT_TRUE(zip.entries()[0].directory);
  EXPECT_EQ(to_string(zip.read(*zip.find("dir/stored.txt"))), poem);
  EXPECT_EQ(to_string(zip.read(*zip.find("dir/deflated.txt"))), poem + poem + poem);
  extract_zip(dir / "c.zip", dir / "out");
  EXPECT_EQ(read_text(dir / "out/dir/deflated.txt"), poem + poem + poem);
}

TEST(Zip, CorruptStoredDataFailsCrc) {
  ScratchDir dir;
  std::string bytes = craft_zip({{"data.bin", "0123456789"}});
  bytes[30 + 8 + 3] = 'X';  // local header (30) + name (8) + 3: inside the stored data
  write_text(dir / "c.zip", bytes);
  const ZipArchive zip(dir / "c.zip");
  expect_zip_error([&] { zip.read(zip.entries().at(0)); }, {"data.bin", "CRC-32 mismatch"});
}

TEST(Zip, WrongCrcFieldIsDetected) {
  ScratchDir dir;
  write_text(dir / "c.zip", craft_zip({{"x.txt", "hello", 8, 0xDEADBEEFu}}));
  const ZipArchive zip(dir / "c.zip");
  expect_zip_error([&] { zip.read(zip.entries().at(0)); }, {"x.txt", "0xdeadbeef"});
}

TEST(Zip, CorruptDeflateStreamIsDetected) {
  ScratchDir dir;
  std::string bytes = craft_zip({{"x.txt", std::string(1000, 'z'), 8}});
  for (std::size_t i = 30 + 5; i < 30 + 5 + 4; ++i) bytes[i] = static_cast<char>(0xFF);
  write_text(dir / "c.zip", bytes);
  const ZipArchive zip(dir / "c.zip");
  expect_zip_error([&] { zip.read(zip.entries().at(0)); }, {"x.txt"});
}

TEST(Zip, TruncatedArchiveIsDetected) {
  ScratchDir dir;
  const std::string bytes = craft_zip({{"a.txt", std::string(3000, 'a'), 0}, {"b.txt", "bbb", 0}});
  // Cut anywhere: the end record goes first.
  for (const std::size_t keep : {bytes.size() - 1, bytes.size() / 2, std::size_t{10}, std::size_t{0}}) {
    write_text(dir / "t.zip", bytes.substr(0, keep));
    expect_zip_error([&] { ZipArchive zip(dir / "t.zip"); }, {"t.zip"});
  }
  // An end record whose directory points past the data (a prefix lost, or a wrong offset).
  write_text(dir / "t.zip", bytes.substr(1000));
  expect_zip_error([&] { ZipArchive zip(dir / "t.zip"); }, {"t.zip"});
}

TEST(Zip, DotDotAndAbsoluteNamesAreRefused) {
  ScratchDir dir;
  for (const std::string name :
       {"../evil.txt", "a/../../evil.txt", "/etc/evil", "a\\..\\evil", "C:/evil", "a//b"}) {
    write_text(dir / "e.zip", craft_zip({{"ok.txt", "fine"}, {name, "evil"}}));
    expect_zip_error([&] { ZipArchive zip(dir / "e.zip"); }, {name, "unsafe path"});
  }
  EXPECT_FALSE(fs::exists(dir.path().parent_path() / "evil.txt"));
  EXPECT_TRUE(is_safe_entry_name("a/b/c.txt"));
  EXPECT_TRUE(is_safe_entry_name("dir/"));
  EXPECT_TRUE(is_safe_entry_name("a..b/c"));
  EXPECT_FALSE(is_safe_entry_name(""));
  EXPECT_FALSE(is_safe_entry_name("./a"));
}

TEST(Zip, UnsupportedMethodIsNamed) {
  ScratchDir dir;
  write_text(dir / "m.zip", craft_zip({{"b.bz2", "BZh9", 12}}));
  expect_zip_error([&] { ZipArchive zip(dir / "m.zip"); }, {"b.bz2", "compression method 12"});
}

TEST(Zip, Zip64IsRefusedSayingSo) {
  ScratchDir dir;
  write_text(dir / "z.zip", craft_zip({{"big.bin", "x", 0, std::nullopt, 0xFFFFFFFFu}}));
  expect_zip_error([&] { ZipArchive zip(dir / "z.zip"); }, {"big.bin", "zip64"});
}

TEST(Zip, NotAZipFile) {
  ScratchDir dir;
  write_text(dir / "n.zip", std::string(200, 'n'));
  expect_zip_error([&] { ZipArchive zip(dir / "n.zip"); }, {"end-of-central-directory"});
  expect_zip_error([&] { ZipArchive zip(dir / "missing.zip"); }, {"cannot open"});
}

}  // namespace
}  // namespace sscm::importer::test
