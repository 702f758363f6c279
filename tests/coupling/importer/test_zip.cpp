// Zip reader (libarchive plus the project's policy, coupling/importer/zip.hpp). Good archives
// are written here with libarchive's writer (deflated, stored, zip64) and with `cmake -E tar`
// (how the build packs FMUs) and must read back byte for byte. A corpus of bad archives is
// derived from a good one by cutting it or patching fields (zip_writer.hpp finds them, APPNOTE
// 4.3): each must be refused with a ZipError whose what() is one line naming the archive (and
// the entry at fault), and none may crash the process or write a file.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <random>

#include "coupling/importer/zip.hpp"
#include "helpers.hpp"
#include "zip_writer.hpp"

namespace sscm::importer::test {
namespace {

namespace fs = std::filesystem;
using Kind = ArchiveItem::Kind;

// --- the good archive and the checks on refusals ----------------------------------------------

const std::string binary_name = "binaries/linux64/model.so";

// Bytes that do not compress: zlib keeps them in stored deflate blocks, where a flipped byte
// breaks no deflate code and only the CRC-32 can see it.
std::string noise(std::size_t n, unsigned seed) {
  std::string s(n, '\0');
  std::mt19937 rng(seed);
  for (char& c : s) c = static_cast<char>(rng() & 0xFF);
  return s;
}

std::string description_text() {
  std::string text;
  for (int i = 0; i < 400; ++i) text += "line " + std::to_string(i) + ": porosity 0.215 &\n";
  return text;
}

// An FMU-shaped archive: a compressible XML, an incompressible binary, an empty file, folders.
std::vector<ArchiveItem> fmu_items() {
  return {{"modelDescription.xml", description_text()},
          {"binaries/", "", Kind::directory},
          {"binaries/linux64/", "", Kind::directory},
          {binary_name, noise(20000, 7) + description_text()},
          {"resources/empty.txt", ""},
          {"documentation/", "", Kind::directory}};
}

// Expects `open` to throw a ZipError whose what() is one line, names `archive` and contains every
// one of `needles`; returns the message.
template <class Open>
std::string expect_refused(Open&& open, const fs::path& archive, std::initializer_list<std::string> needles) {
  try {
    open();
  } catch (const ZipError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << "more than one line: " << what;
    EXPECT_NE(what.find(archive.string()), std::string::npos) << what;
    for (const auto& n : needles)
      EXPECT_NE(what.find(n), std::string::npos) << "no '" << n << "' in: " << what;
    return what;
  }
  ADD_FAILURE() << "no ZipError for " << archive;
  return {};
}

std::string expect_refused(const fs::path& archive, std::initializer_list<std::string> needles,
                           const ZipLimits& limits = {}) {
  return expect_refused([&] { ZipArchive zip(archive, limits); }, archive, needles);
}

// Every entry of `items` that is a file or directory is in `zip` with the same bytes.
void expect_same_entries(const ZipArchive& zip, const std::vector<ArchiveItem>& items) {
  ASSERT_EQ(zip.entries().size(), items.size());
  for (const ArchiveItem& item : items) {
    const ZipEntry* e = zip.find(item.name);
    ASSERT_NE(e, nullptr) << item.name;
    EXPECT_EQ(e->directory, item.kind == Kind::directory) << item.name;
    EXPECT_EQ(to_string(zip.read(*e)), item.kind == Kind::file ? item.data : "") << item.name;
    EXPECT_EQ(e->size, item.kind == Kind::file ? item.data.size() : 0u) << item.name;
  }
}

// --- good archives ----------------------------------------------------------------------------

TEST(Zip, DeflatedAndStoredArchivesRoundTrip) {
  for (const std::string options : {"", "zip:compression=store"}) {
    SCOPED_TRACE(options);
    ScratchDir dir;
    const auto items = fmu_items();
    write_text(dir / "x.zip", write_zip(items, options));
    const ZipArchive zip(dir / "x.zip");
    expect_same_entries(zip, items);

    zip.extract_all(dir / "out");
    EXPECT_EQ(read_text(dir / "out/modelDescription.xml"), items[0].data);
    EXPECT_EQ(read_text(dir / "out" / binary_name), items[3].data);
    EXPECT_TRUE(fs::is_regular_file(dir / "out/resources/empty.txt"));
    EXPECT_EQ(fs::file_size(dir / "out/resources/empty.txt"), 0u);
    EXPECT_TRUE(fs::is_directory(dir / "out/documentation"));
  }
}

TEST(Zip, Zip64ArchiveIsRead) {
  ScratchDir dir;
  const auto items = fmu_items();
  const std::string bytes = write_zip(items, "zip:zip64");
  // The zip64 end-of-central-directory record (APPNOTE 4.3.14) is there: this is zip64.
  ASSERT_NE(bytes.find(std::string("PK\x06\x06", 4)), std::string::npos);
  write_text(dir / "z.zip", bytes);
  expect_same_entries(ZipArchive(dir / "z.zip"), items);
}

TEST(Zip, CmakeTarArchiveRoundTrips) {
  ScratchDir dir;
  const fs::path src = dir / "src";
  const std::string text = description_text();
  const std::string binary = noise(70000, 42);
  write_text(src / "modelDescription.xml", text);
  write_text(src / "binaries/linux64/model.so", binary);
  write_text(src / "resources/empty.txt", "");
  fs::create_directories(src / "documentation");
  const fs::path archive = dir / "x.zip";
  const std::string command = "cd '" + src.string() + "' && '" SSCM_CMAKE_COMMAND "' -E tar cf '" +
                              archive.string() +
                              "' --format=zip modelDescription.xml binaries resources documentation";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;

  const ZipArchive zip(archive);
  ASSERT_NE(zip.find("modelDescription.xml"), nullptr);
  EXPECT_EQ(to_string(zip.read(*zip.find("modelDescription.xml"))), text);
  extract_zip(archive, dir / "out");
  EXPECT_EQ(read_text(dir / "out/modelDescription.xml"), text);
  EXPECT_EQ(read_text(dir / "out/binaries/linux64/model.so"), binary);
  EXPECT_EQ(fs::file_size(dir / "out/resources/empty.txt"), 0u);
  EXPECT_TRUE(fs::is_directory(dir / "out/documentation"));
}

TEST(Zip, ReadOfAnotherArchivesEntryThrows) {
  ScratchDir dir;
  write_text(dir / "x.zip", write_zip({{"a.txt", "a"}}));
  const ZipArchive zip(dir / "x.zip");
  const ZipEntry stranger{"a.txt", 1, false};
  EXPECT_THROW(zip.read(stranger), std::invalid_argument);
}

// --- the corpus of bad archives ------------------------------------------------------------------

TEST(ZipCorpus, TruncatedAtSeveralCutPointsIsRefused) {
  ScratchDir dir;
  const std::string bytes = write_zip(fmu_items());
  const EntryLayout binary = locate(bytes, binary_name);
  const std::size_t central_start = locate(bytes, "modelDescription.xml").central;
  // Inside the first local header, inside the binary's data, at and inside the central
  // directory, inside the end record, one byte short.
  for (const std::size_t keep : {std::size_t{1}, std::size_t{4}, std::size_t{20}, binary.data + 100,
                                 central_start, central_start + 30, bytes.size() - 10, bytes.size() - 1}) {
    SCOPED_TRACE(keep);
    write_text(dir / "t.zip", bytes.substr(0, keep));
    expect_refused(dir / "t.zip", {});
  }
  // The front lost instead (the directory's offsets now point past the data).
  write_text(dir / "t.zip", bytes.substr(1000));
  expect_refused(dir / "t.zip", {});
}

TEST(ZipCorpus, TruncatedAtEveryLengthIsRefused) {
  ScratchDir dir;
  const std::string bytes = write_zip({{"a.txt", "alpha"}, {"b/", "", Kind::directory}, {"b/c", "gamma"}});
  for (std::size_t keep = 1; keep < bytes.size(); ++keep) {
    SCOPED_TRACE(keep);
    write_text(dir / "t.zip", bytes.substr(0, keep));
    expect_refused(dir / "t.zip", {});
  }
}

TEST(ZipCorpus, FlippedBytesInTheBinaryAreRefusedBeforeAnythingIsWritten) {
  ScratchDir dir;
  for (const std::string options : {"", "zip:compression=store"}) {
    const std::string good = write_zip(fmu_items(), options);
    const EntryLayout binary = locate(good, binary_name);
    ASSERT_GT(binary.compressed_size, 1000u);
    // First byte (deflate: the block header), inside the incompressible part (deflate: a stored
    // block, which only the CRC-32 can check), the last byte.
    for (const std::size_t at :
         {std::size_t{0}, std::size_t{5000}, std::size_t{binary.compressed_size - 1}}) {
      SCOPED_TRACE(options + " byte " + std::to_string(at));
      std::string bad = good;
      bad[binary.data + at] = static_cast<char>(bad[binary.data + at] ^ 0x5A);
      write_text(dir / "f.zip", bad);
      const fs::path out = dir / "out";
      expect_refused([&] { extract_zip(dir / "f.zip", out); }, dir / "f.zip", {binary_name});
      EXPECT_FALSE(fs::exists(out)) << "modelDescription.xml comes first but must not be written either";
    }
  }
}

TEST(ZipCorpus, StoredDataWithAFlippedByteFailsTheCrc) {
  // Stored data with the right sizes: nothing but the CRC-32 can tell the byte was changed, so
  // this shows that libarchive verifies it.
  ScratchDir dir;
  std::string bytes = write_zip({{"data.bin", "0123456789"}}, "zip:compression=store");
  const EntryLayout e = locate(bytes, "data.bin");
  ASSERT_EQ(e.method, 0u);
  bytes[e.data + 3] = 'X';
  write_text(dir / "c.zip", bytes);
  expect_refused(dir / "c.zip", {"data.bin", "CRC"});
}

TEST(ZipCorpus, WrongCrcFieldsAreRefused) {
  ScratchDir dir;
  const std::string good = write_zip({{"x.txt", std::string(3000, 'x') + "y"}});
  const EntryLayout e = locate(good, "x.txt");
  ASSERT_EQ(e.method, 8u);
  // The directory's CRC-32 wrong (the writer puts zero in the local header and the CRC in a
  // data descriptor, so the directory's is the one that counts).
  std::string bad = good;
  set32(bad, e.central + 16, 0xDEADBEEFu);
  write_text(dir / "c.zip", bad);
  expect_refused(dir / "c.zip", {"x.txt", "CRC"});
  // A local header CRC-32 that disagrees with the directory's.
  bad = good;
  set32(bad, e.local + 14, 0xDEADBEEFu);
  write_text(dir / "c.zip", bad);
  expect_refused(dir / "c.zip", {"x.txt", "CRC"});
}

TEST(ZipCorpus, CorruptCrcInCmakeArchiveIsRefused) {
  ScratchDir dir;
  write_text(dir / "src/a.txt", std::string(5000, 'a') + "b");
  const fs::path archive = dir / "x.zip";
  const std::string command = "cd '" + (dir / "src").string() + "' && '" SSCM_CMAKE_COMMAND "' -E tar cf '" +
                              archive.string() + "' --format=zip a.txt";
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::string bytes = read_text(archive);
  const EntryLayout e = locate(bytes, "a.txt");
  bytes[e.central + 16] = static_cast<char>(bytes[e.central + 16] ^ 0x01);
  write_text(archive, bytes);
  expect_refused(archive, {"a.txt", "CRC"});
}

TEST(ZipCorpus, ZipSlipNamesAreRefused) {
  ScratchDir dir;
  for (const std::string name : {"../evil", "a/../../evil", "a/./b", "a//b", "a\\..\\evil", "C:/evil"}) {
    SCOPED_TRACE(name);
    write_text(dir / "e.zip", write_zip({{"ok.txt", "fine"}, {name, "evil"}}));
    expect_refused([&] { extract_zip(dir / "e.zip", dir / "out"); }, dir / "e.zip", {"unsafe path"});
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
  EXPECT_FALSE(fs::exists(dir.path().parent_path() / "evil"));
}

TEST(ZipCorpus, AbsoluteNamesAreRefused) {
  ScratchDir dir;
  const std::string target = (dir / "evil").string();
  for (const std::string& name : {target, std::string("/etc/evil")}) {
    write_text(dir / "e.zip", write_zip({{name, "evil"}}));
    expect_refused(dir / "e.zip", {name, "unsafe path"});
  }
  EXPECT_FALSE(fs::exists(target));
}

TEST(ZipCorpus, NameWithANewlineIsRefusedOnOneLine) {
  ScratchDir dir;
  write_text(dir / "e.zip", write_zip({{"line\nbreak.txt", "x"}}));
  expect_refused(dir / "e.zip", {"line\\x0abreak.txt", "unsafe path"});
}

TEST(ZipCorpus, SymbolicLinkEntryIsRefused) {
  ScratchDir dir;
  write_text(dir / "l.zip",
             write_zip({{"ok.txt", "fine"}, {"resources/passwd", "/etc/passwd", Kind::symlink}}));
  expect_refused([&] { extract_zip(dir / "l.zip", dir / "out"); }, dir / "l.zip",
                 {"resources/passwd", "symbolic link", "/etc/passwd"});
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(ZipCorpus, DeviceSocketAndLinkModesAreRefused) {
  // The Unix mode of an entry sits in the high 16 bits of the directory's external attributes
  // (the writer records "made by Unix"): a character device, a block device, a socket, and a
  // symbolic link made by patching a file's mode (its data become the target). libarchive 3.6
  // reports a FIFO mode (0010000) as a regular file, which is then read and extracted as one.
  ScratchDir dir;
  const std::string good = write_zip({{"dev", "/etc/passwd"}}, "zip:compression=store");
  const EntryLayout e = locate(good, "dev");
  for (const std::uint32_t mode : {0020644u, 0060644u, 0140644u, 0120777u}) {
    SCOPED_TRACE(mode);
    std::string bad = good;
    set32(bad, e.central + 38, mode << 16);
    write_text(dir / "d.zip", bad);
    expect_refused(dir / "d.zip",
                   {"dev", mode == 0120777u ? "symbolic link" : "not a regular file or a directory"});
  }
}

TEST(ZipCorpus, DeclaredSizeFarAboveTheRealOneIsRefused) {
  // The binary declared 2 GiB long (never allocated: the data are read in chunks and end long
  // before). libarchive refuses a directory that disagrees with the local header; with both
  // headers telling the same lie, deflated data end early and stored data run past the file.
  ScratchDir dir;
  const std::vector<ArchiveItem> items{{"a.txt", "short"}, {binary_name, noise(3000, 1)}};
  const std::uint32_t lie = 0x7FFFFFF0u;
  for (const std::string options : {"", "zip:compression=store"}) {
    const std::string good = write_zip(items, options);
    const EntryLayout e = locate(good, binary_name);
    std::string bad = good;
    set32(bad, e.central + 24, lie);  // uncompressed size in the directory only
    write_text(dir / "s.zip", bad);
    expect_refused(dir / "s.zip", {binary_name});
    // Uncompressed (deflated) or both sizes (stored) in the directory and the local header.
    bad = good;
    for (const std::size_t field : {e.central + 24, e.local + 22}) set32(bad, field, lie);
    if (options.empty()) {
      write_text(dir / "s.zip", bad);
      expect_refused(dir / "s.zip", {binary_name});
    } else {
      for (const std::size_t field : {e.central + 20, e.local + 18}) set32(bad, field, lie);
      write_text(dir / "s.zip", bad);
      expect_refused(dir / "s.zip", {binary_name});
    }
  }
}

TEST(ZipCorpus, EmptyFileIsRefused) {
  ScratchDir dir;
  write_text(dir / "empty.zip", "");
  expect_refused(dir / "empty.zip", {"empty file"});
}

TEST(ZipCorpus, NonZipFilesAreRefused) {
  ScratchDir dir;
  write_text(dir / "n.zip", std::string(200, 'n'));
  expect_refused(dir / "n.zip", {"not a zip archive"});
  write_text(dir / "r.zip", noise(5000, 3));
  expect_refused(dir / "r.zip", {"not a zip archive"});
  write_text(dir / "p.zip", "PK not really");
  expect_refused(dir / "p.zip", {"not a zip archive"});
  // A tar archive: a format libarchive reads, but not the one asked for.
  const std::string command =
      "cd '" + dir.path().string() + "' && '" SSCM_CMAKE_COMMAND "' -E tar cf t.zip --format=pax n.zip";
  ASSERT_EQ(std::system(command.c_str()), 0);
  expect_refused(dir / "t.zip", {"not a zip archive"});
  expect_refused(dir / "missing.zip", {"cannot open"});
  expect_refused(dir.path(), {"not a regular file"});
}

TEST(ZipCorpus, UnsupportedMethodIsRefused) {
  // Method 1 ("shrunk", APPNOTE 4.4.5) in both headers of a stored entry.
  ScratchDir dir;
  std::string bytes = write_zip({{"old.bin", "0123456789"}}, "zip:compression=store");
  const EntryLayout e = locate(bytes, "old.bin");
  set16(bytes, e.local + 8, 1);
  set16(bytes, e.central + 10, 1);
  write_text(dir / "m.zip", bytes);
  expect_refused(dir / "m.zip", {"old.bin"});
}

TEST(ZipCorpus, EncryptedEntryIsRefused) {
  ScratchDir dir;
  write_text(dir / "c.zip", write_zip({{"secret.txt", "hidden"}}, "zip:encryption=zipcrypt", "password"));
  expect_refused(dir / "c.zip", {"secret.txt", "encrypted"});
}

TEST(ZipCorpus, DuplicateNamesAreRefused) {
  ScratchDir dir;
  write_text(dir / "d.zip", write_zip({{"a.txt", "first"}, {"a.txt", "second"}}));
  expect_refused(dir / "d.zip", {"a.txt", "second entry of this name"});
  write_text(dir / "d.zip", write_zip({{"a", "a file"}, {"a/", "", Kind::directory}}));
  expect_refused(dir / "d.zip", {"a/", "second entry of this name"});
}

// Every single flipped byte of a small archive: refused with one line, or read with the original
// bytes under every original name (the CRC-32 covers the data; a flip in a timestamp or an
// unused field is harmless). Never a crash, never another exception.
TEST(ZipCorpus, EverySingleFlippedByteIsRefusedOrReadsTheOriginal) {
  ScratchDir dir;
  const std::vector<ArchiveItem> items{
      {"modelDescription.xml", "<fmiModelDescription/> <fmiModelDescription/>"},
      {"binaries/", "", Kind::directory},
      {"binaries/model.so", noise(64, 5)}};
  for (const std::string options : {"", "zip:compression=store"}) {
    const std::string good = write_zip(items, options);
    int refused = 0;
    for (std::size_t at = 0; at < good.size(); ++at) {
      SCOPED_TRACE(options + " byte " + std::to_string(at));
      std::string bad = good;
      bad[at] = static_cast<char>(bad[at] ^ 0xFF);
      write_text(dir / "f.zip", bad);
      try {
        const ZipArchive zip(dir / "f.zip");
        for (const ArchiveItem& item : items) {
          if (const ZipEntry* e = zip.find(item.name)) {
            EXPECT_EQ(to_string(zip.read(*e)), item.kind == Kind::file ? item.data : "");
          }
        }
      } catch (const ZipError& e) {
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
        ++refused;
      }
    }
    // About half the bytes are timestamps, uid/gid, version fields and the data descriptor
    // (which the seekable reader does not use): those flips are harmless.
    EXPECT_GT(refused, static_cast<int>(good.size()) / 3) << options;
  }
}

// --- limits ---------------------------------------------------------------------------------------

TEST(ZipLimits, DefaultsAreTheNamedConstants) {
  const ZipLimits limits;
  EXPECT_EQ(limits.max_total_bytes, std::uint64_t{256} * 1024 * 1024);
  EXPECT_EQ(limits.max_entry_bytes, max_zip_entry_bytes);
  EXPECT_EQ(limits.max_entries, max_zip_entries);
}

TEST(ZipLimits, EntryAboveTheLimitIsRefusedWhileInflating) {
  // 4 MiB of zeros deflate to a few KiB; the limit is 1 MiB. The declared size is then set to
  // 1000 bytes: the count is of the bytes inflated, so the refusal is the same.
  ScratchDir dir;
  ZipLimits limits;
  limits.max_entry_bytes = std::uint64_t{1} << 20;
  std::string bytes = write_zip({{"bomb.bin", std::string(std::size_t{4} << 20, '\0')}});
  ASSERT_LT(bytes.size(), 64u * 1024u);
  write_text(dir / "b.zip", bytes);
  expect_refused(dir / "b.zip", {"bomb.bin", "1 MiB", "limit per entry"}, limits);
  const EntryLayout bomb = locate(bytes, "bomb.bin");
  set32(bytes, bomb.central + 24, 1000);
  if (get32(bytes, bomb.local + 22) != 0) set32(bytes, bomb.local + 22, 1000);
  write_text(dir / "b.zip", bytes);
  expect_refused(dir / "b.zip", {"bomb.bin", "1 MiB", "limit per entry"}, limits);
}

TEST(ZipLimits, ArchiveAboveTheTotalLimitIsRefused) {
  ScratchDir dir;
  ZipLimits limits;
  limits.max_total_bytes = std::uint64_t{1} << 20;
  const std::string part(600u * 1024u, 'p');
  write_text(dir / "t.zip", write_zip({{"a", part}, {"b", part}, {"c", part}}));
  expect_refused(dir / "t.zip", {"'b'", "limit per archive"}, limits);
}

TEST(ZipLimits, TooManyEntriesAreRefused) {
  ScratchDir dir;
  std::vector<ArchiveItem> items;
  for (int i = 0; i < 12; ++i) items.push_back({std::string(1, 'f').append(std::to_string(i)), "x"});
  write_text(dir / "m.zip", write_zip(items));
  ZipLimits limits;
  limits.max_entries = 10;
  expect_refused(dir / "m.zip", {"more than 10 entries"}, limits);
  limits.max_entries = 12;
  EXPECT_EQ(ZipArchive(dir / "m.zip", limits).entries().size(), 12u);
}

// --- names ----------------------------------------------------------------------------------------

TEST(Zip, SafeEntryNames) {
  EXPECT_TRUE(is_safe_entry_name("a/b/c.txt"));
  EXPECT_TRUE(is_safe_entry_name("dir/"));
  EXPECT_TRUE(is_safe_entry_name("a..b/c"));
  EXPECT_FALSE(is_safe_entry_name(""));
  EXPECT_FALSE(is_safe_entry_name("./a"));
  EXPECT_FALSE(is_safe_entry_name("a/.."));
  EXPECT_FALSE(is_safe_entry_name("/a"));
  EXPECT_FALSE(is_safe_entry_name("a\\b"));
  EXPECT_FALSE(is_safe_entry_name("C:a"));
  EXPECT_FALSE(is_safe_entry_name(std::string("a\0b", 3)));
  EXPECT_FALSE(is_safe_entry_name("a\nb"));
}

}  // namespace
}  // namespace sscm::importer::test
