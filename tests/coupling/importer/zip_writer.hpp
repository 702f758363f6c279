// Test helpers that make zip archives in memory with libarchive's writer, and find the bytes of
// one entry in them (APPNOTE.TXT 4.3.7 local header, 4.3.12 central directory header) so that a
// test can derive a bad archive from a good one by patching a field or flipping a byte.
#pragma once
#include <archive.h>
#include <archive_entry.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace sscm::importer::test {

struct ArchiveItem {
  enum class Kind { file, directory, symlink };
  std::string name;
  std::string data;  // a file's bytes; a symbolic link's target
  Kind kind = Kind::file;
};

/// A zip archive of `items`, in order. `options` are libarchive write options
/// ("zip:compression=store", "zip:zip64"); `passphrase` turns on the encryption they name.
inline std::string write_zip(const std::vector<ArchiveItem>& items, const std::string& options = "",
                             const char* passphrase = nullptr) {
  struct Writer {
    archive* a = archive_write_new();
    ~Writer() { archive_write_free(a); }
  } w;
  std::string out;
  const auto check = [&](int rc, const char* what) {
    if (rc != ARCHIVE_OK)
      throw std::runtime_error(std::string(what) + ": " +
                               (archive_error_string(w.a) ? archive_error_string(w.a) : "?"));
  };
  check(archive_write_set_format_zip(w.a), "archive_write_set_format_zip");
  if (!options.empty()) check(archive_write_set_options(w.a, options.c_str()), "archive_write_set_options");
  if (passphrase) check(archive_write_set_passphrase(w.a, passphrase), "archive_write_set_passphrase");
  // No padding of the last block: the end-of-central-directory record must end the file.
  check(archive_write_set_bytes_in_last_block(w.a, 1), "archive_write_set_bytes_in_last_block");
  const auto append = [](archive*, void* client, const void* buffer, size_t length) -> la_ssize_t {
    static_cast<std::string*>(client)->append(static_cast<const char*>(buffer), length);
    return static_cast<la_ssize_t>(length);
  };
  check(archive_write_open(w.a, &out, nullptr, append, nullptr), "archive_write_open");
  for (const ArchiveItem& item : items) {
    archive_entry* e = archive_entry_new();
    archive_entry_set_pathname(e, item.name.c_str());
    archive_entry_set_mtime(e, 1700000000, 0);
    switch (item.kind) {
      case ArchiveItem::Kind::file:
        archive_entry_set_filetype(e, AE_IFREG);
        archive_entry_set_perm(e, 0644);
        archive_entry_set_size(e, static_cast<la_int64_t>(item.data.size()));
        break;
      case ArchiveItem::Kind::directory:
        archive_entry_set_filetype(e, AE_IFDIR);
        archive_entry_set_perm(e, 0755);
        break;
      case ArchiveItem::Kind::symlink:
        archive_entry_set_filetype(e, AE_IFLNK);
        archive_entry_set_perm(e, 0777);
        archive_entry_set_symlink(e, item.data.c_str());
        break;
    }
    const int rc = archive_write_header(w.a, e);
    archive_entry_free(e);
    check(rc, "archive_write_header");
    if (item.kind == ArchiveItem::Kind::file && !item.data.empty()) {
      const la_ssize_t n = archive_write_data(w.a, item.data.data(), item.data.size());
      if (n != static_cast<la_ssize_t>(item.data.size())) throw std::runtime_error("archive_write_data");
    }
    check(archive_write_finish_entry(w.a), "archive_write_finish_entry");
  }
  check(archive_write_close(w.a), "archive_write_close");
  return out;
}

inline std::uint32_t get32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i)
    v = (v << 8) | static_cast<unsigned char>(s.at(at + static_cast<std::size_t>(i)));
  return v;
}
inline std::uint32_t get16(const std::string& s, std::size_t at) {
  return static_cast<unsigned char>(s.at(at)) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(s.at(at + 1))) << 8);
}
inline void set32(std::string& s, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) s.at(at + i) = static_cast<char>((v >> (8 * i)) & 0xFF);
}
inline void set16(std::string& s, std::size_t at, std::uint32_t v) {
  s.at(at) = static_cast<char>(v & 0xFF);
  s.at(at + 1) = static_cast<char>((v >> 8) & 0xFF);
}

/// Where one entry's records and data lie in an archive (32-bit fields: not for zip64).
struct EntryLayout {
  std::size_t central = 0;  // its central directory header
  std::size_t local = 0;    // its local header
  std::size_t data = 0;     // its (compressed) data
  std::uint32_t compressed_size = 0;
  std::uint32_t method = 0;
};

/// The layout of the entry called `name`; fails the test when there is none.
inline EntryLayout locate(const std::string& zip, const std::string& name) {
  const std::string signature("PK\x01\x02", 4);
  for (std::size_t at = zip.find(signature); at != std::string::npos; at = zip.find(signature, at + 1)) {
    if (at + 46 > zip.size()) break;
    const std::size_t name_len = get16(zip, at + 28);
    if (zip.compare(at + 46, name_len, name) != 0 || name_len != name.size()) continue;
    EntryLayout layout;
    layout.central = at;
    layout.method = get16(zip, at + 10);
    layout.compressed_size = get32(zip, at + 20);
    layout.local = get32(zip, at + 42);
    layout.data = layout.local + 30 + get16(zip, layout.local + 26) + get16(zip, layout.local + 28);
    return layout;
  }
  ADD_FAILURE() << "no central directory header for '" << name << "'";
  return {};
}

}  // namespace sscm::importer::test
