// Content checksums of what a column run writes and reads back (checkpoint.h5): a 64-bit FNV-1a
// hash (dem/common/hash.hpp) of every dataset's values, kept beside it as the string attribute
// "fnv1a64" (16 hex digits), and of the files the case names (the pressure history, the porosity
// log, the parameter and class scaling tables), so that a restart can tell a damaged file or an
// input edited between the stop and the restart from the state it was written from.
//
// FNV-1a detects accidental damage (a flipped byte, a block of zeros, a cut file); it is not a
// cryptographic hash and does not guard against a forger. Values are hashed in a fixed byte
// order (IEEE doubles and int64 little endian), so a checksum does not depend on the host.
#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "dem/common/hash.hpp"
#include "dem/io/h5.hpp"
#include "reservoir/column_case.hpp"

namespace sscm::reservoir {

/// A running FNV-1a hash over typed values.
class ContentHash {
 public:
  ContentHash& add(std::span<const std::byte> bytes);
  ContentHash& add(std::string_view text);  // its length, then its bytes (so "ab","c" != "a","bc")
  ContentHash& add(std::span<const double> values);
  ContentHash& add(double value);
  ContentHash& add(std::int64_t value);
  /// The hash as 16 lowercase hex digits.
  [[nodiscard]] std::string hex() const;

 private:
  void add_raw(std::span<const unsigned char> bytes);
  std::uint64_t h_ = dem::common::fnv1a_offset_basis;
};

/// What a damaged or mismatched file throws: one line naming the file and what is wrong.
struct DamagedFile : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The name of the checksum attribute of a dataset.
inline constexpr const char* kChecksumAttribute = "fnv1a64";

/// write_array / write_bytes with the checksum attribute beside the data.
void write_checked(dem::io::H5File& f, std::string_view group, std::string_view name,
                   std::span<const double> data, std::vector<std::size_t> dims, std::string_view unit);
void write_checked(dem::io::H5File& f, std::string_view group, std::string_view name,
                   std::span<const std::byte> data);
/// The dataset at `path`, checked against its checksum attribute; DamagedFile ("FILE: dataset
/// PATH ...") when the attribute is missing or does not match.
std::vector<double> read_checked_doubles(const dem::io::H5File& f, const std::string& path);
std::vector<std::byte> read_checked_bytes(const dem::io::H5File& f, const std::string& path);

/// One file a case names, with the checksum of its content.
struct InputFile {
  std::string role;  // "pressure history", "porosity log", "parameter table", "class scaling table"
  std::filesystem::path path;
  std::string checksum;  // ContentHash of the bytes
};
/// The files `c` names (from its history_path, porosity_source, parameter_table_file and
/// class_scaling_file), each with the checksum of what is on disk now. Throws std::runtime_error
/// naming a file that cannot be read.
std::vector<InputFile> case_input_files(const ColumnCase& c);

}  // namespace sscm::reservoir
