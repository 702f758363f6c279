// Reading .zip archives (an .fmu is one) with libarchive's seekable zip reader, which takes the
// central directory as the truth (PKWARE APPNOTE.TXT 6.3, sections 4.3.12 and 4.3.16): zip64
// archives are read; the methods are libarchive's (stored and deflate are what FMI 2.0 allows);
// encrypted entries and multi-disk archives are refused. libarchive checks every entry's CRC-32
// (and its sizes) when the entry's data are read, and reports a mismatch as an error.
//
// The project's policy for archives that come from third parties, on top of libarchive:
// - entry names are safe relative paths (is_safe_entry_name): no absolute path, no "..";
// - only regular files and directories: no symbolic or hard links, devices or FIFOs;
// - no two entries with the same name;
// - at most ZipLimits::max_entries entries and max_entry_bytes / max_total_bytes uncompressed
//   bytes, counted while the data are inflated in chunks (never allocated from a size the
//   archive declares);
// - every entry is read and checked when the archive is opened, so nothing is extracted or
//   loaded from an archive that has one bad entry.
// Every refusal is a ZipError whose what() is one line naming the archive and, where one is at
// fault, the entry.
#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "coupling/importer/error.hpp"

namespace sscm::importer {

/// Default limits of ZipLimits: far above any FMU this project builds (the RVE's .fmu holds
/// about 1 MB), far below what would exhaust the memory of a node.
inline constexpr std::uint64_t max_zip_total_bytes = std::uint64_t{256} << 20;  // 256 MiB per archive
inline constexpr std::uint64_t max_zip_entry_bytes = std::uint64_t{128} << 20;  // 128 MiB per entry
inline constexpr std::size_t max_zip_entries = 10000;

/// What a ZipArchive accepts; bytes are uncompressed.
struct ZipLimits {
  std::uint64_t max_entry_bytes = max_zip_entry_bytes;
  std::uint64_t max_total_bytes = max_zip_total_bytes;
  std::size_t max_entries = max_zip_entries;
};

/// One entry of the archive.
struct ZipEntry {
  std::string name;        // path inside the archive, '/'-separated, checked safe
  std::uint64_t size = 0;  // uncompressed bytes, as read (not as declared)
  bool directory = false;
};

/// A zip archive read fully into memory (FMUs are small). Construction reads every entry,
/// applies the policy in the file comment and has libarchive verify each entry's CRC-32, so a
/// ZipArchive that exists holds only checked data. Throws ZipError.
class ZipArchive {
 public:
  explicit ZipArchive(const std::filesystem::path& archive, const ZipLimits& limits = {});

  const std::vector<ZipEntry>& entries() const noexcept { return entries_; }
  /// The entry called `name`, or nullptr.
  const ZipEntry* find(const std::string& name) const;
  /// The uncompressed, CRC-checked data of one entry of this archive (empty for a directory).
  /// Throws std::invalid_argument for an entry of another archive.
  const std::vector<std::byte>& read(const ZipEntry& entry) const;
  /// Writes every entry below `destination` (created if missing), creating directories. Throws
  /// ZipError when a file cannot be written.
  void extract_all(const std::filesystem::path& destination) const;

 private:
  [[noreturn]] void fail(const std::string& what) const;
  [[noreturn]] void fail(const std::string& entry_name, const std::string& what) const;
  void read_all(const ZipLimits& limits);

  std::filesystem::path path_;
  std::vector<ZipEntry> entries_;
  std::vector<std::vector<std::byte>> data_;  // data_[i] belongs to entries_[i]
};

/// Convenience: ZipArchive(archive, limits).extract_all(destination). Nothing is written when
/// any entry of the archive is refused.
void extract_zip(const std::filesystem::path& archive, const std::filesystem::path& destination,
                 const ZipLimits& limits = {});

/// Whether `name` is a safe relative archive path: not empty, no leading '/', no drive letter,
/// no backslash, no control character (NUL included), no empty, "." or ".." component (a
/// trailing '/' of a directory excepted). Exposed for the tests.
bool is_safe_entry_name(const std::string& name);

}  // namespace sscm::importer
