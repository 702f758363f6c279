// Content checksums; see content_hash.hpp.
#include "reservoir/content_hash.hpp"

#include <fmt/format.h>

#include <array>
#include <bit>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

#include "dem/common/hash.hpp"
#include "dem/io/case_reader.hpp"

namespace sscm::reservoir {
namespace {

std::array<unsigned char, 8> little_endian(std::uint64_t v) {
  std::array<unsigned char, 8> b{};
  for (std::size_t i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));
  return b;
}

std::string stored_checksum(const dem::io::H5File& f, const std::string& path) {
  if (!f.exists(path)) throw DamagedFile(fmt::format("{}: dataset {} is missing", f.path().string(), path));
  try {
    return f.read_string_attribute(path, kChecksumAttribute);
  } catch (const std::exception&) {
    throw DamagedFile(fmt::format("{}: dataset {} has no readable checksum ({} attribute)", f.path().string(),
                                  path, kChecksumAttribute));
  }
}

void compare(const dem::io::H5File& f, const std::string& path, const std::string& stored,
             const std::string& computed) {
  if (stored != computed)
    throw DamagedFile(
        fmt::format("{}: dataset {} does not match its checksum (stored {}, content {}): the "
                    "file is damaged",
                    f.path().string(), path, stored, computed));
}

std::string file_checksum(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("cannot read {}: {}", path.string(), std::strerror(errno)));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(fmt::format("cannot read {}", path.string()));
  return ContentHash().add(std::span(reinterpret_cast<const std::byte*>(bytes.data()), bytes.size())).hex();
}

}  // namespace

void ContentHash::add_raw(std::span<const unsigned char> bytes) {
  h_ = dem::common::fnv1a(std::as_bytes(bytes), h_);
}

ContentHash& ContentHash::add(std::span<const std::byte> bytes) {
  add_raw({reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()});
  return *this;
}

ContentHash& ContentHash::add(std::string_view text) {
  add(static_cast<std::int64_t>(text.size()));
  add_raw({reinterpret_cast<const unsigned char*>(text.data()), text.size()});
  return *this;
}

ContentHash& ContentHash::add(std::span<const double> values) {
  add(static_cast<std::int64_t>(values.size()));
  for (double v : values) add(v);
  return *this;
}

ContentHash& ContentHash::add(double value) {
  add_raw(little_endian(std::bit_cast<std::uint64_t>(value)));
  return *this;
}

ContentHash& ContentHash::add(std::int64_t value) {
  add_raw(little_endian(static_cast<std::uint64_t>(value)));
  return *this;
}

std::string ContentHash::hex() const { return fmt::format("{:016x}", h_); }

void write_checked(dem::io::H5File& f, std::string_view group, std::string_view name,
                   std::span<const double> data, std::vector<std::size_t> dims, std::string_view unit) {
  f.write_array(group, name, data, std::move(dims), unit);
  f.write_attribute(std::string(group) + "/" + std::string(name), kChecksumAttribute,
                    ContentHash().add(data).hex());
}

void write_checked(dem::io::H5File& f, std::string_view group, std::string_view name,
                   std::span<const std::byte> data) {
  f.write_bytes(group, name, data);
  f.write_attribute(std::string(group) + "/" + std::string(name), kChecksumAttribute,
                    ContentHash().add(data).hex());
}

std::vector<double> read_checked_doubles(const dem::io::H5File& f, const std::string& path) {
  const std::string stored = stored_checksum(f, path);
  std::vector<double> data = f.read_doubles(path);
  compare(f, path, stored, ContentHash().add(data).hex());
  return data;
}

std::vector<std::byte> read_checked_bytes(const dem::io::H5File& f, const std::string& path) {
  const std::string stored = stored_checksum(f, path);
  std::vector<std::byte> data = f.read_bytes(path);
  compare(f, path, stored, ContentHash().add(data).hex());
  return data;
}

std::vector<InputFile> case_input_files(const ColumnCase& c) {
  std::vector<InputFile> files;
  auto add = [&](std::string role, std::filesystem::path path) {
    std::string sum = file_checksum(path);
    files.push_back({std::move(role), std::move(path), std::move(sum)});
  };
  add("pressure history", c.history_path);
  if (c.porosity_source != "uniform") add("porosity log", c.porosity_source);
  if (!c.material.parameter_table_file.empty())
    add("parameter table", dem::config::case_path(c.directory, c.material.parameter_table_file));
  if (c.material.kind == coupling::PointKind::fmu) add("FMU", c.material.fmu_path);
  if (!c.class_scaling_file.empty())
    add("class scaling table", dem::config::case_path(c.directory, c.class_scaling_file));
  return files;
}

}  // namespace sscm::reservoir
