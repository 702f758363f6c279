// Reading .zip archives (an .fmu is one): the End-Of-Central-Directory record, the central
// directory, and the entries' data, stored (method 0) or deflated (method 8, raw deflate via
// zlib), each checked against its CRC-32. Layout per PKWARE APPNOTE.TXT 6.3, sections 4.3.7
// (local file header), 4.3.12 (central directory header) and 4.3.16 (end of central directory).
// Not supported, with an error that says so: zip64, encryption, multi-disk archives, methods
// other than 0 and 8.
#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "coupling/importer/error.hpp"

namespace sscm::importer {

/// One entry of the central directory.
struct ZipEntry {
  std::string name;                   // path inside the archive, '/'-separated
  std::uint16_t method = 0;           // 0 stored, 8 deflate
  std::uint32_t crc32 = 0;            // of the uncompressed data
  std::uint64_t compressed_size = 0;  // bytes
  std::uint64_t size = 0;             // uncompressed bytes
  std::uint64_t local_header_offset = 0;
  bool directory = false;  // name ends with '/'
};

/// A zip archive read fully into memory (FMUs are small). Construction parses and validates the
/// central directory (sizes and offsets inside the file, safe names); data are decompressed and
/// CRC-checked when read. Throws ZipError naming the archive and, where one is at fault, the
/// entry.
class ZipArchive {
 public:
  explicit ZipArchive(const std::filesystem::path& archive);

  const std::vector<ZipEntry>& entries() const noexcept { return entries_; }
  /// The entry called `name`, or nullptr.
  const ZipEntry* find(const std::string& name) const;
  /// The uncompressed, CRC-checked data of one entry.
  std::vector<std::byte> read(const ZipEntry& entry) const;
  /// Writes every entry below `destination` (created if missing), creating directories.
  void extract_all(const std::filesystem::path& destination) const;

 private:
  [[noreturn]] void fail(const std::string& what) const;
  [[noreturn]] void fail(const ZipEntry& entry, const std::string& what) const;
  void parse_central_directory();

  std::filesystem::path path_;
  std::vector<std::byte> bytes_;
  std::vector<ZipEntry> entries_;
};

/// Convenience: ZipArchive(archive).extract_all(destination).
void extract_zip(const std::filesystem::path& archive, const std::filesystem::path& destination);

/// Whether `name` is a safe relative archive path: not empty, no leading '/', no drive letter,
/// no backslash, no NUL, no "." or ".." component. Exposed for the tests.
bool is_safe_entry_name(const std::string& name);

}  // namespace sscm::importer
