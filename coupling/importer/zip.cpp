// Zip reader for FMU archives; see zip.hpp for the format references and the limits.
#include "coupling/importer/zip.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

namespace sscm::importer {
namespace {

constexpr std::uint32_t local_header_signature = 0x04034b50;
constexpr std::uint32_t central_header_signature = 0x02014b50;
constexpr std::uint32_t end_of_central_directory_signature = 0x06054b50;
constexpr std::uint32_t zip64_locator_signature = 0x07064b50;
constexpr std::size_t end_of_central_directory_size = 22;
constexpr std::size_t central_header_size = 46;
constexpr std::size_t local_header_size = 30;
constexpr std::size_t max_comment_size = 0xFFFF;

std::uint16_t read_u16(const std::vector<std::byte>& b, std::size_t at) {
  return static_cast<std::uint16_t>(std::to_integer<unsigned>(b[at]) |
                                    (std::to_integer<unsigned>(b[at + 1]) << 8));
}

std::uint32_t read_u32(const std::vector<std::byte>& b, std::size_t at) {
  return static_cast<std::uint32_t>(read_u16(b, at)) |
         (static_cast<std::uint32_t>(read_u16(b, at + 2)) << 16);
}

std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

std::uint32_t crc_of(const std::vector<std::byte>& data) {
  // zlib's crc32 takes uInt lengths: feed it in chunks.
  uLong crc = crc32(0L, Z_NULL, 0);
  const auto* p = reinterpret_cast<const Bytef*>(data.data());
  std::size_t left = data.size();
  while (left > 0) {
    const auto chunk = static_cast<uInt>(std::min<std::size_t>(left, 1u << 30));
    crc = crc32(crc, p, chunk);
    p += chunk;
    left -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

// Owns a zlib inflate stream (raw deflate, no zlib/gzip header).
class Inflater {
 public:
  Inflater() {
    stream_ = z_stream{};
    ok_ = inflateInit2(&stream_, -MAX_WBITS) == Z_OK;
  }
  ~Inflater() {
    if (ok_) inflateEnd(&stream_);
  }
  Inflater(const Inflater&) = delete;
  Inflater& operator=(const Inflater&) = delete;
  bool ok() const { return ok_; }
  z_stream& stream() { return stream_; }

 private:
  z_stream stream_;
  bool ok_ = false;
};

}  // namespace

bool is_safe_entry_name(const std::string& name) {
  if (name.empty() || name.front() == '/') return false;
  if (name.find('\\') != std::string::npos || name.find('\0') != std::string::npos) return false;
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

ZipArchive::ZipArchive(const std::filesystem::path& archive) : path_(archive) {
  std::ifstream in(archive, std::ios::binary);
  if (!in) throw ZipError("cannot open zip archive '" + archive.string() + "'");
  in.seekg(0, std::ios::end);
  const auto length = static_cast<std::size_t>(in.tellg());
  in.seekg(0, std::ios::beg);
  bytes_.resize(length);
  if (length > 0 && !in.read(reinterpret_cast<char*>(bytes_.data()), static_cast<std::streamsize>(length)))
    throw ZipError("cannot read zip archive '" + archive.string() + "'");
  parse_central_directory();
}

void ZipArchive::fail(const std::string& what) const {
  throw ZipError("zip archive '" + path_.string() + "': " + what);
}

void ZipArchive::fail(const ZipEntry& entry, const std::string& what) const {
  throw ZipError("zip archive '" + path_.string() + "', entry '" + entry.name + "': " + what);
}

void ZipArchive::parse_central_directory() {
  const std::size_t n = bytes_.size();
  if (n < end_of_central_directory_size)
    fail("too short to be a zip archive (" + std::to_string(n) + " bytes; truncated?)");
  // The EOCD record is the last 22 bytes plus a comment of up to 64 KiB: search backwards.
  std::size_t eocd = std::numeric_limits<std::size_t>::max();
  const std::size_t lowest =
      n - end_of_central_directory_size - std::min(max_comment_size, n - end_of_central_directory_size);
  for (std::size_t at = n - end_of_central_directory_size + 1; at-- > lowest;) {
    if (read_u32(bytes_, at) == end_of_central_directory_signature &&
        at + end_of_central_directory_size + read_u16(bytes_, at + 20) == n) {
      eocd = at;
      break;
    }
  }
  if (eocd == std::numeric_limits<std::size_t>::max())
    fail("no end-of-central-directory record (not a zip archive, or truncated)");
  if (eocd >= 20 && read_u32(bytes_, eocd - 20) == zip64_locator_signature)
    fail("zip64 archives are not supported");
  const std::uint16_t disk = read_u16(bytes_, eocd + 4);
  const std::uint16_t cd_disk = read_u16(bytes_, eocd + 6);
  const std::uint16_t entries_here = read_u16(bytes_, eocd + 8);
  const std::uint16_t entries_total = read_u16(bytes_, eocd + 10);
  const std::uint32_t cd_size = read_u32(bytes_, eocd + 12);
  const std::uint32_t cd_offset = read_u32(bytes_, eocd + 16);
  if (entries_total == 0xFFFF || cd_size == 0xFFFFFFFFu || cd_offset == 0xFFFFFFFFu)
    fail("zip64 archives are not supported");
  if (disk != 0 || cd_disk != 0 || entries_here != entries_total)
    fail("multi-disk (split) archives are not supported");
  if (static_cast<std::uint64_t>(cd_offset) + cd_size > eocd)
    fail("central directory lies outside the file (truncated or corrupt)");

  std::size_t at = cd_offset;
  const std::size_t cd_end = static_cast<std::size_t>(cd_offset) + cd_size;
  entries_.reserve(entries_total);
  for (unsigned i = 0; i < entries_total; ++i) {
    if (at + central_header_size > cd_end || read_u32(bytes_, at) != central_header_signature)
      fail("central directory entry " + std::to_string(i) + " is corrupt");
    ZipEntry e;
    const std::uint16_t made_by_host = static_cast<std::uint16_t>(read_u16(bytes_, at + 4) >> 8);
    const std::uint16_t flags = read_u16(bytes_, at + 8);
    e.method = read_u16(bytes_, at + 10);
    e.crc32 = read_u32(bytes_, at + 16);
    const std::uint32_t csize = read_u32(bytes_, at + 20);
    const std::uint32_t usize = read_u32(bytes_, at + 24);
    const std::uint16_t name_len = read_u16(bytes_, at + 28);
    const std::uint16_t extra_len = read_u16(bytes_, at + 30);
    const std::uint16_t comment_len = read_u16(bytes_, at + 32);
    const std::uint16_t start_disk = read_u16(bytes_, at + 34);
    const std::uint32_t external_attributes = read_u32(bytes_, at + 38);
    const std::uint32_t offset = read_u32(bytes_, at + 42);
    if (at + central_header_size + name_len + extra_len + comment_len > cd_end)
      fail("central directory entry " + std::to_string(i) + " runs past the directory");
    e.name.assign(reinterpret_cast<const char*>(bytes_.data() + at + central_header_size), name_len);
    e.compressed_size = csize;
    e.size = usize;
    e.local_header_offset = offset;
    e.directory = !e.name.empty() && e.name.back() == '/';
    at += central_header_size + name_len + extra_len + comment_len;

    if (csize == 0xFFFFFFFFu || usize == 0xFFFFFFFFu || offset == 0xFFFFFFFFu || start_disk == 0xFFFF)
      fail(e, "zip64 entries are not supported");
    if (!is_safe_entry_name(e.name))
      fail(e, "unsafe path (absolute, '..' or '.' component, backslash or empty); refused");
    if (flags & 0x1u) fail(e, "encrypted entries are not supported");
    if (e.method != 0 && e.method != 8)
      fail(e, "compression method " + std::to_string(e.method) +
                  " is not supported (only 0 stored and 8 deflate)");
    // Unix mode in the high 16 bits of the external attributes when made on Unix: refuse
    // symbolic links, which could point outside the destination.
    if (made_by_host == 3 && ((external_attributes >> 16) & 0170000u) == 0120000u)
      fail(e, "symbolic links are not supported; refused");
    if (e.method == 0 && e.compressed_size != e.size)
      fail(e, "stored entry with different compressed and uncompressed sizes (corrupt)");
    // The local header must lie inside the file, before the central directory.
    if (static_cast<std::uint64_t>(offset) + local_header_size > cd_offset ||
        read_u32(bytes_, offset) != local_header_signature)
      fail(e, "local header missing or corrupt (truncated archive?)");
    entries_.push_back(std::move(e));
  }
}

const ZipEntry* ZipArchive::find(const std::string& name) const {
  const auto it =
      std::find_if(entries_.begin(), entries_.end(), [&](const ZipEntry& e) { return e.name == name; });
  return it == entries_.end() ? nullptr : &*it;
}

std::vector<std::byte> ZipArchive::read(const ZipEntry& e) const {
  const std::size_t lh = e.local_header_offset;
  const std::uint16_t name_len = read_u16(bytes_, lh + 26);
  const std::uint16_t extra_len = read_u16(bytes_, lh + 28);
  // Sizes and CRC come from the central directory: with a data descriptor (flag bit 3) the
  // local header holds zeros.
  const std::uint64_t data_start = lh + local_header_size + name_len + extra_len;
  if (data_start + e.compressed_size > bytes_.size())
    fail(e, "data run past the end of the file (truncated archive)");
  const auto* src = bytes_.data() + data_start;

  std::vector<std::byte> out(e.size);
  if (e.method == 0) {
    std::copy(src, src + e.compressed_size, out.begin());
  } else {
    Inflater inflater;
    if (!inflater.ok()) fail(e, "zlib inflateInit2 failed");
    z_stream& zs = inflater.stream();
    // Sizes are below 4 GiB (no zip64), so they fit zlib's uInt.
    zs.next_in = const_cast<Bytef*>(reinterpret_cast<const Bytef*>(src));
    zs.avail_in = static_cast<uInt>(e.compressed_size);
    // One spare byte detects data that inflate to more than the declared size.
    std::vector<std::byte> buffer(e.size + 1);
    zs.next_out = reinterpret_cast<Bytef*>(buffer.data());
    zs.avail_out = static_cast<uInt>(buffer.size());
    const int rc = inflate(&zs, Z_FINISH);
    if (rc != Z_STREAM_END) {
      const std::string why = zs.msg ? zs.msg
                                     : (rc == Z_BUF_ERROR ? "data end early or exceed the declared size"
                                                          : "code " + std::to_string(rc));
      fail(e, "deflate data are corrupt (" + why + ")");
    }
    if (zs.total_out != e.size)
      fail(e, "inflated to " + std::to_string(zs.total_out) + " bytes, the directory says " +
                  std::to_string(e.size) + " (corrupt)");
    std::copy(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(e.size), out.begin());
  }
  const std::uint32_t crc = crc_of(out);
  if (crc != e.crc32)
    fail(e, "CRC-32 mismatch (directory " + hex32(e.crc32) + ", data " + hex32(crc) + "): corrupt archive");
  return out;
}

void ZipArchive::extract_all(const std::filesystem::path& destination) const {
  namespace fs = std::filesystem;
  fs::create_directories(destination);
  for (const ZipEntry& e : entries_) {
    // Names are checked safe in the constructor, so the target lies below destination.
    const fs::path target = destination / fs::path(e.name).relative_path();
    if (e.directory) {
      fs::create_directories(target);
      continue;
    }
    const std::vector<std::byte> data = read(e);
    if (target.has_parent_path()) fs::create_directories(target.parent_path());
    std::ofstream out(target, std::ios::binary | std::ios::trunc);
    if (!out) fail(e, "cannot create '" + target.string() + "'");
    out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    if (!out) fail(e, "cannot write '" + target.string() + "'");
  }
}

void extract_zip(const std::filesystem::path& archive, const std::filesystem::path& destination) {
  ZipArchive(archive).extract_all(destination);
}

}  // namespace sscm::importer
