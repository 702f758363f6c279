// Zip reader for FMU archives: libarchive does the format, this file the policy; see zip.hpp.
#include "coupling/importer/zip.hpp"

#include <archive.h>
#include <archive_entry.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <stdexcept>
#include <string_view>
#include <system_error>

namespace sscm::importer {
namespace {

namespace fs = std::filesystem;

// libarchive reads the file through its own buffer of this size.
constexpr std::size_t read_block_bytes = 64 * 1024;

struct ReaderFree {
  void operator()(archive* reader) const { archive_read_free(reader); }
};
using Reader = std::unique_ptr<archive, ReaderFree>;

// `text` on one line: control characters (a newline in an entry name, the trailing "\n" of
// some libarchive messages) become \xNN escapes, trailing whitespace goes.
std::string one_line(std::string_view text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' '))
    text.remove_suffix(1);
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\x%02x", u);
      out += escape;
    } else {
      out += c;
    }
  }
  return out;
}

std::string libarchive_error(archive* reader) {
  const char* why = archive_error_string(reader);
  return std::string("libarchive: ") + (why ? one_line(why) : "unknown error");
}

// A limit in MiB where it is whole MiB, else in bytes.
std::string size_text(std::uint64_t bytes) {
  constexpr std::uint64_t mib = std::uint64_t{1} << 20;
  return bytes % mib == 0 ? std::to_string(bytes / mib) + " MiB" : std::to_string(bytes) + " bytes";
}

// The name libarchive gives an entry: UTF-8 when it can convert it, else the raw bytes.
const char* entry_name(archive_entry* entry) {
  if (const char* utf8 = archive_entry_pathname_utf8(entry)) return utf8;
  return archive_entry_pathname(entry);
}

std::string without_trailing_slash(std::string name) {
  while (!name.empty() && name.back() == '/') name.pop_back();
  return name;
}

}  // namespace

bool is_safe_entry_name(const std::string& name) {
  if (name.empty() || name.front() == '/') return false;
  for (const char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\\' || u < 0x20 || u == 0x7f) return false;  // NUL and newlines among them
  }
  if (name.size() >= 2 && name[1] == ':') return false;  // "C:..." drive letter
  std::size_t start = 0;
  while (start <= name.size()) {
    std::size_t end = name.find('/', start);
    if (end == std::string::npos) end = name.size();
    const std::string_view part(name.data() + start, end - start);
    // An empty part is only allowed as the trailing one of a directory entry ("dir/").
    if (part.empty() && end != name.size()) return false;
    if (part == "." || part == "..") return false;
    start = end + 1;
  }
  return true;
}

ZipArchive::ZipArchive(const fs::path& archive, const ZipLimits& limits) : path_(archive) {
  std::error_code ec;
  const fs::file_status status = fs::status(archive, ec);
  if (!fs::exists(status)) fail("cannot open: no such file");
  if (!fs::is_regular_file(status)) fail("cannot open: not a regular file");
  if (fs::file_size(archive, ec) == 0) fail("empty file (0 bytes), not a zip archive");
  read_all(limits);
}

void ZipArchive::fail(const std::string& what) const {
  throw ZipError("zip archive '" + one_line(path_.string()) + "': " + one_line(what));
}

void ZipArchive::fail(const std::string& entry_name, const std::string& what) const {
  throw ZipError("zip archive '" + one_line(path_.string()) + "', entry '" + one_line(entry_name) +
                 "': " + one_line(what));
}

void ZipArchive::read_all(const ZipLimits& limits) {
  Reader owner(archive_read_new());
  archive* reader = owner.get();
  if (!reader) fail("libarchive: archive_read_new failed (out of memory)");
  // Only the seekable zip reader: it trusts the central directory (where the Unix mode, and so
  // a symbolic link, is recorded), not the local headers a streaming reader would go by.
  if (archive_read_support_format_zip_seekable(reader) != ARCHIVE_OK) fail(libarchive_error(reader));
  if (archive_read_open_filename(reader, path_.c_str(), read_block_bytes) != ARCHIVE_OK)
    fail("not a zip archive, or truncated or corrupt (" + libarchive_error(reader) + ")");

  std::set<std::string> seen;  // names without a trailing '/': "a" and "a/" collide
  std::uint64_t total_bytes = 0;
  for (;;) {
    archive_entry* entry = nullptr;
    const int header = archive_read_next_header(reader, &entry);
    if (header == ARCHIVE_EOF) break;
    // A warning (a local header that disagrees with the central directory, a name that cannot
    // be converted) is a refusal too: the archive is not what it says it is.
    if (header != ARCHIVE_OK) {
      const char* name = header == ARCHIVE_WARN && entry ? entry_name(entry) : nullptr;
      const std::string what =
          (entries_.empty() && header == ARCHIVE_FATAL ? "not a zip archive, or truncated or corrupt ("
                                                       : "corrupt or unsupported (") +
          libarchive_error(reader) + ")";
      if (name) fail(name, what);
      fail(what);
    }
    if (entries_.size() == limits.max_entries)
      fail("more than " + std::to_string(limits.max_entries) + " entries; refused");
    const char* raw_name = entry_name(entry);
    if (!raw_name) fail("entry " + std::to_string(entries_.size()) + " has no readable name");

    ZipEntry e;
    e.name = raw_name;
    if (!is_safe_entry_name(e.name))
      fail(e.name,
           "unsafe path (absolute, '..' or '.' component, backslash, control character or empty); refused");
    if (archive_entry_is_encrypted(entry)) fail(e.name, "encrypted entries are not supported");
    const auto type = archive_entry_filetype(entry);
    if (const char* target = archive_entry_hardlink(entry))
      fail(e.name, std::string("hard link (to '") + target + "'); links are refused");
    if (type == AE_IFLNK) {
      const char* target = archive_entry_symlink(entry);
      fail(e.name, std::string("symbolic link (to '") + (target ? target : "?") + "'); links are refused");
    }
    if (type != AE_IFREG && type != AE_IFDIR)
      fail(e.name, "not a regular file or a directory (file type " + std::to_string(type) + "); refused");
    e.directory = type == AE_IFDIR;
    if (!e.directory && e.name.back() == '/') fail(e.name, "a file whose name ends with '/' (corrupt)");
    if (!seen.insert(without_trailing_slash(e.name)).second)
      fail(e.name, "a second entry of this name; refused");

    // The data, in the chunks libarchive inflates, counted against the limits before they are
    // kept. libarchive checks the CRC-32 and the sizes when the last chunk comes, so every entry
    // is read to its end.
    std::vector<std::byte> data;
    for (;;) {
      const void* block = nullptr;
      std::size_t block_bytes = 0;
      la_int64_t offset = 0;
      const int rc = archive_read_data_block(reader, &block, &block_bytes, &offset);
      if (rc == ARCHIVE_EOF) break;
      if (rc != ARCHIVE_OK) fail(e.name, "corrupt data (" + libarchive_error(reader) + ")");
      if (offset < 0 || static_cast<std::uint64_t>(offset) != data.size())
        fail(e.name, "data out of order (corrupt)");
      if (block_bytes > limits.max_entry_bytes - data.size())
        fail(e.name, "more than " + size_text(limits.max_entry_bytes) +
                         " uncompressed, the limit per entry; refused");
      if (block_bytes > limits.max_total_bytes - total_bytes)
        fail(e.name, "the archive holds more than " + size_text(limits.max_total_bytes) +
                         " uncompressed, the limit per archive; refused");
      const auto* bytes = static_cast<const std::byte*>(block);
      data.insert(data.end(), bytes, bytes + block_bytes);
      total_bytes += block_bytes;
    }
    if (e.directory && !data.empty()) fail(e.name, "a directory with data (corrupt)");
    // libarchive compares the sizes too; this holds whatever its version does.
    if (archive_entry_size_is_set(entry) && archive_entry_size(entry) >= 0 &&
        static_cast<std::uint64_t>(archive_entry_size(entry)) != data.size())
      fail(e.name, "holds " + std::to_string(data.size()) + " bytes, the directory says " +
                       std::to_string(archive_entry_size(entry)) + " (corrupt)");
    e.size = data.size();
    entries_.push_back(std::move(e));
    data_.push_back(std::move(data));
  }
  if (archive_read_close(reader) != ARCHIVE_OK) fail(libarchive_error(reader));
}

const ZipEntry* ZipArchive::find(const std::string& name) const {
  const auto it =
      std::find_if(entries_.begin(), entries_.end(), [&](const ZipEntry& e) { return e.name == name; });
  return it == entries_.end() ? nullptr : &*it;
}

const std::vector<std::byte>& ZipArchive::read(const ZipEntry& entry) const {
  // Pointer comparison through std::less: defined for pointers into different arrays.
  const std::less<const ZipEntry*> before;
  if (entries_.empty() || before(&entry, entries_.data()) ||
      !before(&entry, entries_.data() + entries_.size()))
    throw std::invalid_argument("ZipArchive::read: entry '" + one_line(entry.name) + "' is not of archive '" +
                                one_line(path_.string()) + "'");
  return data_[static_cast<std::size_t>(&entry - entries_.data())];
}

void ZipArchive::extract_all(const fs::path& destination) const {
  std::error_code ec;
  fs::create_directories(destination, ec);
  if (ec) fail("cannot create '" + destination.string() + "': " + ec.message());
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const ZipEntry& e = entries_[i];
    // Names are checked safe when the archive is read, so the target lies below destination.
    const fs::path target = destination / fs::path(e.name).relative_path();
    if (e.directory) {
      fs::create_directories(target, ec);
      if (ec) fail(e.name, "cannot create '" + target.string() + "': " + ec.message());
      continue;
    }
    if (target.has_parent_path()) {
      fs::create_directories(target.parent_path(), ec);
      if (ec) fail(e.name, "cannot create '" + target.parent_path().string() + "': " + ec.message());
    }
    std::ofstream out(target, std::ios::binary | std::ios::trunc);
    if (!out) fail(e.name, "cannot create '" + target.string() + "'");
    out.write(reinterpret_cast<const char*>(data_[i].data()), static_cast<std::streamsize>(data_[i].size()));
    if (!out) fail(e.name, "cannot write '" + target.string() + "'");
  }
}

void extract_zip(const fs::path& archive, const fs::path& destination, const ZipLimits& limits) {
  ZipArchive(archive, limits).extract_all(destination);
}

}  // namespace sscm::importer
