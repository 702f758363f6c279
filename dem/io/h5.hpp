// HDF5 output for the DEM through the HDF5 C API (serial flavour): RAII owners for
// hid_t handles, and H5File, which writes attributes, Series (series.hpp) and n-d
// arrays into groups it creates on demand, and reads them back for tests.
//
// Every HDF5 failure becomes a std::runtime_error naming the file, the object and
// the innermost message of the HDF5 error stack; HDF5's own printing to stderr is
// switched off (H5Eset_auto2) by every H5File constructor. Plain serial HDF5 is not
// thread-safe: use H5File from one thread at a time.
//
// Written files are atomic: a file made by the constructor (or create_atomic) or opened by
// open_atomic lives in memory (HDF5's core driver without a backing store), and close() or
// commit() writes its image to disk in one atomic, durable write (atomic_file.hpp). HDF5 never
// touches the disk for such a file, so a full disk or any write error is one exception from
// close()/commit() naming the file, never a half-written file, a temporary left behind or a
// failing close in HDF5's exit handler (which crashes the process). The destructor of a file
// that was not closed commits it, ignoring errors, unless an exception is on its way: a writer
// interrupted by an exception leaves the disk as it was. Only open_read_write changes a file on
// disk in place.
//
// On-disk conventions: doubles are IEEE 64-bit little endian, integers signed 64-bit
// little endian, strings variable-length UTF-8 (h5py reads them as str). Every
// dataset carries a string attribute "unit". A dataset is contiguous up to
// 64 Ki elements and chunked + gzip level 4 above.
#pragma once

#include <hdf5.h>

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "dem/io/series.hpp"

namespace dem::io {

// Owns one HDF5 identifier and releases it with `Close` (H5Fclose, H5Gclose, ...).
// Move-only; an empty handle holds H5I_INVALID_HID.
template <herr_t (*Close)(hid_t)>
class H5Handle {
 public:
  H5Handle() noexcept = default;
  explicit H5Handle(hid_t id) noexcept : id_(id) {}
  H5Handle(H5Handle&& other) noexcept : id_(std::exchange(other.id_, H5I_INVALID_HID)) {}
  H5Handle& operator=(H5Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
    }
    return *this;
  }
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  ~H5Handle() { reset(); }

  [[nodiscard]] hid_t get() const noexcept { return id_; }
  [[nodiscard]] bool valid() const noexcept { return id_ >= 0; }
  // Gives up ownership without closing.
  hid_t release() noexcept { return std::exchange(id_, H5I_INVALID_HID); }
  // Closes the identifier now; a failure to close is ignored (destructor path).
  void reset() noexcept {
    if (id_ >= 0) {
      Close(id_);
    }
    id_ = H5I_INVALID_HID;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
};

using H5FileHandle = H5Handle<H5Fclose>;
using H5GroupHandle = H5Handle<H5Gclose>;
using H5DatasetHandle = H5Handle<H5Dclose>;
using H5DataspaceHandle = H5Handle<H5Sclose>;
using H5AttributeHandle = H5Handle<H5Aclose>;
using H5DatatypeHandle = H5Handle<H5Tclose>;
using H5PropertyListHandle = H5Handle<H5Pclose>;
using H5ObjectHandle = H5Handle<H5Oclose>;  // a group or dataset opened with H5Oopen

// An open HDF5 file. Paths inside the file are '/'-separated, absolute or relative
// to the root ("/a/b" == "a/b"); "" and "/" name the root group. Names of datasets
// and attributes must be non-empty and hold no '/' (std::invalid_argument otherwise).
// Writing a dataset or attribute that already exists replaces it (the space of a
// replaced dataset is not reclaimed, as usual with HDF5).
class H5File {
 public:
  // Creates `path` (in memory: see above); close() replaces an existing file and creates missing
  // parent directories.
  explicit H5File(const std::filesystem::path& path);
  // Opens an existing file read-only / read-write (in place, on disk).
  static H5File open_read(const std::filesystem::path& path);
  static H5File open_read_write(const std::filesystem::path& path);
  // The constructor's atomic file, by name; and an existing file read into memory to be changed,
  // atomically replaced by close(). Nothing reaches `path` before commit() or close().
  static H5File create_atomic(const std::filesystem::path& path);
  static H5File open_atomic(const std::filesystem::path& path);

  H5File(H5File&&) noexcept = default;
  H5File& operator=(H5File&&) noexcept = default;
  // Commits an atomic file without reporting errors (call close() to see them), unless an
  // exception is propagating; closes every file.
  ~H5File();

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

  // Flushes and closes the file, throwing std::runtime_error if HDF5 reports a
  // failure. Any later call on this object throws.
  void close();
  // Atomic files only: writes the file as it is now to `path` (atomically, durably) and keeps it
  // open for more changes; throws std::runtime_error naming the file on a write error (the file
  // on disk is then the previous commit). std::logic_error for a file that is not atomic.
  void commit();

  // True if every component of `object_path` exists (the root always does).
  [[nodiscard]] bool exists(std::string_view object_path) const;

  // Scalar attribute `name` on the object at `object_path`: an existing group or
  // dataset, else a group created with its missing parents.
  void write_attribute(std::string_view object_path, std::string_view name, std::string_view value);
  void write_attribute(std::string_view object_path, std::string_view name, double value);
  void write_attribute(std::string_view object_path, std::string_view name, std::int64_t value);
  // Other integer types (int, std::size_t, ...) are stored as int64; throws
  // std::out_of_range for an unsigned value above INT64_MAX.
  template <std::integral Integer>
  requires(!std::same_as<Integer, bool> &&
           !std::same_as<Integer, std::int64_t>) void write_attribute(std::string_view object_path,
                                                                      std::string_view name, Integer value) {
    if constexpr (std::is_unsigned_v<Integer>) {
      if (value > static_cast<std::make_unsigned_t<std::int64_t>>(std::numeric_limits<std::int64_t>::max())) {
        throw std::out_of_range("H5File: attribute '" + std::string(name) + "' does not fit in int64");
      }
    }
    write_attribute(object_path, name, static_cast<std::int64_t>(value));
  }

  // One 1-D double dataset per column, named after the column, each with the
  // attribute "unit" = series.units[c]. The group is created on demand.
  void write_series(std::string_view group_path, const Series& series);

  // Dataset `name` in `group_path` of shape `dims` (row-major; empty dims = 1-D of
  // data.size()), with the attribute "unit" (may be empty for plain counts).
  // Throws std::invalid_argument if the product of dims differs from data.size().
  void write_array(std::string_view group_path, std::string_view name, std::span<const double> data,
                   std::vector<std::size_t> dims, std::string_view unit);
  void write_array(std::string_view group_path, std::string_view name, std::span<const std::int64_t> data,
                   std::vector<std::size_t> dims, std::string_view unit);

  // Raw bytes (checkpoints) as a 1-D uint8 dataset, contiguous and not compressed: a sample's
  // state (mostly doubles) deflates by little at much cost, and a checksum guards it anyway.
  void write_bytes(std::string_view group_path, std::string_view name, std::span<const std::byte> data);

  // Readers (tests, post-processing). Whole dataset, flattened row-major, converted
  // to the requested type by HDF5.
  [[nodiscard]] std::vector<double> read_doubles(std::string_view dataset_path) const;
  [[nodiscard]] std::vector<std::int64_t> read_int64s(std::string_view dataset_path) const;
  [[nodiscard]] std::vector<std::byte> read_bytes(std::string_view dataset_path) const;
  [[nodiscard]] std::vector<std::size_t> read_dims(std::string_view dataset_path) const;
  [[nodiscard]] std::string read_string_attribute(std::string_view object_path, std::string_view name) const;
  [[nodiscard]] double read_double_attribute(std::string_view object_path, std::string_view name) const;
  [[nodiscard]] std::int64_t read_int64_attribute(std::string_view object_path, std::string_view name) const;

 private:
  H5File(std::filesystem::path path, H5FileHandle file, bool atomic = false);

  // Opens the group at `group_path`, creating it and its missing parents.
  H5GroupHandle require_group(std::string_view group_path);
  // Opens the object at `object_path` if it exists, else creates it as a group.
  H5ObjectHandle open_or_create_object(std::string_view object_path);
  // Opens an existing attribute for reading.
  H5AttributeHandle open_attribute(std::string_view object_path, std::string_view name) const;
  // Replaces attribute `name` of `object` with a scalar of `file_type`, written from
  // `buffer` as `memory_type`.
  void write_scalar_attribute(hid_t object, std::string_view object_path, std::string_view name,
                              hid_t file_type, hid_t memory_type, const void* buffer);
  void write_dataset(std::string_view group_path, std::string_view name, hid_t file_type, hid_t memory_type,
                     const void* data, std::size_t count, std::vector<std::size_t> dims,
                     std::string_view unit, bool compress = true);
  template <typename Value>
  std::vector<Value> read_dataset(std::string_view dataset_path, hid_t memory_type) const;

  std::filesystem::path path_;
  H5FileHandle file_;
  bool atomic_ = false;         // in memory, written by commit() / close()
  int exceptions_at_open_ = 0;  // std::uncaught_exceptions() when made
};

}  // namespace dem::io
