// H5File: HDF5 output through the C API; see h5.hpp for the conventions.
#include "dem/io/h5.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <functional>
#include <numeric>

#include "dem/io/atomic_file.hpp"

namespace dem::io {

namespace {

// Datasets above this many elements are chunked and compressed: small ones stay
// contiguous, which is faster to write and read and what every tool expects.
constexpr std::size_t contiguous_limit_elements = 64 * 1024;
constexpr unsigned gzip_level = 4;

void silence_hdf5_error_printing() {
  // Errors reach the caller as exceptions; HDF5's own stderr dump would only repeat them.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

struct ErrorStackSummary {
  std::string innermost_message;  // most specific description
  std::string api_function;       // the H5* call the program made
};

herr_t collect_error(unsigned index, const H5E_error2_t* error, void* client) {
  auto* summary = static_cast<ErrorStackSummary*>(client);
  // Walking upward: entry 0 is where HDF5 first detected the error, the last one
  // is the public API function.
  if (index == 0 && error->desc != nullptr) {
    summary->innermost_message = error->desc;
  }
  if (error->func_name != nullptr) {
    summary->api_function = error->func_name;
  }
  return 0;
}

// Reads and clears the current HDF5 error stack.
std::string take_error_stack_summary() {
  ErrorStackSummary summary;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_error, &summary);
  H5Eclear2(H5E_DEFAULT);
  if (summary.innermost_message.empty()) {
    return "no message on the HDF5 error stack";
  }
  // HDF5's file-driver messages span lines ("time = ...\n, filename = ..."): one line for the user.
  std::string message = summary.api_function + ": " + summary.innermost_message;
  std::replace(message.begin(), message.end(), '\n', ' ');
  return message;
}

[[noreturn]] void throw_h5_error(std::string_view what_failed, const std::filesystem::path& file) {
  throw std::runtime_error(fmt::format("HDF5 error in '{}': cannot {} ({})", file.string(), what_failed,
                                       take_error_stack_summary()));
}

hid_t checked(hid_t id, std::string_view what_failed, const std::filesystem::path& file) {
  if (id < 0) {
    throw_h5_error(what_failed, file);
  }
  return id;
}

void checked_status(herr_t status, std::string_view what_failed, const std::filesystem::path& file) {
  if (status < 0) {
    throw_h5_error(what_failed, file);
  }
}

// "/a//b/" -> {"a", "b"}; "." components are dropped.
std::vector<std::string_view> split_path(std::string_view path) {
  std::vector<std::string_view> components;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    const std::string_view component = path.substr(start, end - start);
    if (!component.empty() && component != ".") {
      components.push_back(component);
    }
    start = end + 1;
  }
  return components;
}

// Absolute form of `path`: "a/b/" -> "/a/b", "" -> "/".
std::string normalized(std::string_view path) {
  std::string result;
  for (const auto component : split_path(path)) {
    result += '/';
    result += component;
  }
  return result.empty() ? std::string("/") : result;
}

std::string child_path(std::string_view group_path, std::string_view name) {
  std::string result = normalized(group_path);
  if (result.back() != '/') {
    result += '/';
  }
  result += name;
  return result;
}

void validate_name(std::string_view name, std::string_view kind) {
  if (name.empty() || name == "." || name.find('/') != std::string_view::npos) {
    throw std::invalid_argument(
        fmt::format("H5File: {} name '{}' must be non-empty and hold no '/'", kind, name));
  }
}

H5DatatypeHandle utf8_string_type(const std::filesystem::path& file) {
  H5DatatypeHandle type(checked(H5Tcopy(H5T_C_S1), "create string type", file));
  checked_status(H5Tset_size(type.get(), H5T_VARIABLE), "create string type", file);
  checked_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), "create string type", file);
  return type;
}

}  // namespace

H5File::H5File(const std::filesystem::path& path) : H5File(create_atomic(path)) {}

H5File::H5File(std::filesystem::path path, H5FileHandle file, bool atomic)
    : path_(std::move(path)),
      file_(std::move(file)),
      atomic_(atomic),
      exceptions_at_open_(std::uncaught_exceptions()) {}

H5File::~H5File() {
  if (atomic_ && file_.valid() && std::uncaught_exceptions() <= exceptions_at_open_) {
    try {
      commit();
    } catch (...) {  // a destructor reports nothing: close() is the call that does
    }
  }
}

H5File H5File::open_read(const std::filesystem::path& path) {
  silence_hdf5_error_printing();
  H5FileHandle file(
      checked(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open file for reading", path));
  return H5File(path, std::move(file));
}

H5File H5File::open_read_write(const std::filesystem::path& path) {
  silence_hdf5_error_printing();
  H5FileHandle file(checked(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), "open file for writing", path));
  return H5File(path, std::move(file));
}

namespace {

// File access through memory only: the image grows in steps of 1 MiB and is never written by HDF5.
H5PropertyListHandle in_memory_access(const std::filesystem::path& path) {
  H5PropertyListHandle access(checked(H5Pcreate(H5P_FILE_ACCESS), "set up in-memory access", path));
  checked_status(H5Pset_fapl_core(access.get(), std::size_t{1} << 20, /*backing_store=*/0),
                 "set up in-memory access", path);
  return access;
}

}  // namespace

H5File H5File::create_atomic(const std::filesystem::path& path) {
  silence_hdf5_error_printing();
  const H5PropertyListHandle access = in_memory_access(path);
  H5FileHandle file(checked(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()),
                            "create file in memory", path));
  return H5File(path, std::move(file), true);
}

H5File H5File::open_atomic(const std::filesystem::path& path) {
  silence_hdf5_error_printing();
  const H5PropertyListHandle access = in_memory_access(path);
  H5FileHandle file(
      checked(H5Fopen(path.c_str(), H5F_ACC_RDWR, access.get()), "open file for changes in memory", path));
  return H5File(path, std::move(file), true);
}

void H5File::commit() {
  if (!atomic_) {
    throw std::logic_error(fmt::format("H5File::commit: '{}' is not an atomic file", path_.string()));
  }
  if (!file_.valid()) {
    throw std::runtime_error(fmt::format("HDF5 error in '{}': cannot commit a closed file", path_.string()));
  }
  checked_status(H5Fflush(file_.get(), H5F_SCOPE_GLOBAL), "flush the in-memory file", path_);
  const ssize_t size = H5Fget_file_image(file_.get(), nullptr, 0);
  if (size < 0) {
    throw_h5_error("take the file image", path_);
  }
  std::vector<std::byte> image(static_cast<std::size_t>(size));
  if (H5Fget_file_image(file_.get(), image.data(), image.size()) != size) {
    throw_h5_error("take the file image", path_);
  }
  write_file_atomically(path_, image);
}

void H5File::close() {
  if (atomic_ && file_.valid()) {
    commit();  // on a write error the in-memory file is still closed, by the handle
  }
  if (file_.valid()) {
    checked_status(H5Fclose(file_.release()), "close file", path_);
  }
}

bool H5File::exists(std::string_view object_path) const {
  std::string prefix;
  for (const auto component : split_path(object_path)) {
    prefix += '/';
    prefix += component;
    // Check each level: H5Lexists fails rather than answering for a missing parent.
    const htri_t present = H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT);
    if (present < 0) {
      throw_h5_error(fmt::format("look up '{}'", prefix), path_);
    }
    if (present == 0) {
      return false;
    }
  }
  return true;
}

H5GroupHandle H5File::require_group(std::string_view group_path) {
  H5GroupHandle group(checked(H5Gopen2(file_.get(), "/", H5P_DEFAULT), "open group '/'", path_));
  std::string current;
  for (const auto component : split_path(group_path)) {
    const std::string name(component);
    current += '/';
    current += name;
    const htri_t present = H5Lexists(group.get(), name.c_str(), H5P_DEFAULT);
    if (present < 0) {
      throw_h5_error(fmt::format("look up '{}'", current), path_);
    }
    if (present > 0) {
      group = H5GroupHandle(checked(H5Gopen2(group.get(), name.c_str(), H5P_DEFAULT),
                                    fmt::format("open group '{}'", current), path_));
    } else {
      group =
          H5GroupHandle(checked(H5Gcreate2(group.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                                fmt::format("create group '{}'", current), path_));
    }
  }
  return group;
}

H5ObjectHandle H5File::open_or_create_object(std::string_view object_path) {
  if (exists(object_path)) {
    const std::string path = normalized(object_path);
    return H5ObjectHandle(checked(H5Oopen(file_.get(), path.c_str(), H5P_DEFAULT),
                                  fmt::format("open object '{}'", path), path_));
  }
  // H5Oclose closes any object, a group included.
  return H5ObjectHandle(require_group(object_path).release());
}

void H5File::write_scalar_attribute(hid_t object, std::string_view object_path, std::string_view name,
                                    hid_t file_type, hid_t memory_type, const void* buffer) {
  validate_name(name, "attribute");
  const std::string attribute_name(name);
  const std::string what = fmt::format("write attribute '{}' of '{}'", name, normalized(object_path));
  const htri_t present = H5Aexists(object, attribute_name.c_str());
  if (present < 0) {
    throw_h5_error(what, path_);
  }
  if (present > 0) {
    // Replace rather than overwrite: the old one may have another type or size.
    checked_status(H5Adelete(object, attribute_name.c_str()), what, path_);
  }
  H5DataspaceHandle space(checked(H5Screate(H5S_SCALAR), what, path_));
  H5AttributeHandle attribute(
      checked(H5Acreate2(object, attribute_name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
              what, path_));
  checked_status(H5Awrite(attribute.get(), memory_type, buffer), what, path_);
}

void H5File::write_attribute(std::string_view object_path, std::string_view name, std::string_view value) {
  H5ObjectHandle object = open_or_create_object(object_path);
  H5DatatypeHandle type = utf8_string_type(path_);
  const std::string text(value);  // HDF5 wants a NUL-terminated copy
  const char* text_pointer = text.c_str();
  write_scalar_attribute(object.get(), object_path, name, type.get(), type.get(), &text_pointer);
}

void H5File::write_attribute(std::string_view object_path, std::string_view name, double value) {
  H5ObjectHandle object = open_or_create_object(object_path);
  write_scalar_attribute(object.get(), object_path, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}

void H5File::write_attribute(std::string_view object_path, std::string_view name, std::int64_t value) {
  H5ObjectHandle object = open_or_create_object(object_path);
  write_scalar_attribute(object.get(), object_path, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
}

void H5File::write_series(std::string_view group_path, const Series& series) {
  if (series.units.size() != series.names.size() || series.columns.size() != series.names.size()) {
    throw std::invalid_argument(
        fmt::format("H5File::write_series: {} names, {} units and {} columns; they must match",
                    series.names.size(), series.units.size(), series.columns.size()));
  }
  require_group(group_path);  // an empty series still leaves its group
  for (std::size_t c = 0; c < series.names.size(); ++c) {
    write_array(group_path, series.names[c], series.columns[c], {}, series.units[c]);
  }
}

void H5File::write_array(std::string_view group_path, std::string_view name, std::span<const double> data,
                         std::vector<std::size_t> dims, std::string_view unit) {
  write_dataset(group_path, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data.data(), data.size(),
                std::move(dims), unit);
}

void H5File::write_array(std::string_view group_path, std::string_view name,
                         std::span<const std::int64_t> data, std::vector<std::size_t> dims,
                         std::string_view unit) {
  write_dataset(group_path, name, H5T_STD_I64LE, H5T_NATIVE_INT64, data.data(), data.size(), std::move(dims),
                unit);
}

void H5File::write_bytes(std::string_view group_path, std::string_view name,
                         std::span<const std::byte> data) {
  write_dataset(group_path, name, H5T_STD_U8LE, H5T_NATIVE_UINT8, data.data(), data.size(), {}, "", false);
}

void H5File::write_dataset(std::string_view group_path, std::string_view name, hid_t file_type,
                           hid_t memory_type, const void* data, std::size_t count,
                           std::vector<std::size_t> dims, std::string_view unit, bool compress) {
  validate_name(name, "dataset");
  if (dims.empty()) {
    dims.push_back(count);
  }
  const std::size_t dims_product =
      std::accumulate(dims.begin(), dims.end(), std::size_t{1}, std::multiplies<>());
  if (dims_product != count) {
    throw std::invalid_argument(fmt::format("H5File: dataset '{}' has {} values but dims {} hold {}",
                                            child_path(group_path, name), count, fmt::join(dims, " x "),
                                            dims_product));
  }

  const std::string dataset_path = child_path(group_path, name);
  const std::string what = fmt::format("write dataset '{}'", dataset_path);
  H5GroupHandle group = require_group(group_path);

  const std::vector<hsize_t> extent(dims.begin(), dims.end());
  const int rank = static_cast<int>(extent.size());
  H5DataspaceHandle space(checked(H5Screate_simple(rank, extent.data(), nullptr), what, path_));
  H5PropertyListHandle creation(checked(H5Pcreate(H5P_DATASET_CREATE), what, path_));
  if (compress && count > contiguous_limit_elements) {
    // Chunks of whole rows, about contiguous_limit_elements values each.
    std::vector<hsize_t> chunk = extent;
    const hsize_t row_elements =
        std::accumulate(extent.begin() + 1, extent.end(), hsize_t{1}, std::multiplies<>());
    chunk[0] = std::clamp<hsize_t>(contiguous_limit_elements / row_elements, 1, extent[0]);
    checked_status(H5Pset_chunk(creation.get(), rank, chunk.data()), what, path_);
    checked_status(H5Pset_deflate(creation.get(), gzip_level), what, path_);
  }

  const std::string link_name(name);
  const htri_t present = H5Lexists(group.get(), link_name.c_str(), H5P_DEFAULT);
  if (present < 0) {
    throw_h5_error(what, path_);
  }
  if (present > 0) {
    checked_status(H5Ldelete(group.get(), link_name.c_str(), H5P_DEFAULT), what, path_);
  }
  H5DatasetHandle dataset(checked(H5Dcreate2(group.get(), link_name.c_str(), file_type, space.get(),
                                             H5P_DEFAULT, creation.get(), H5P_DEFAULT),
                                  what, path_));
  if (count > 0) {  // H5Dwrite rejects a null buffer even for an empty selection
    checked_status(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), what, path_);
  }

  H5DatatypeHandle string_type = utf8_string_type(path_);
  const std::string unit_text(unit);
  const char* unit_pointer = unit_text.c_str();
  write_scalar_attribute(dataset.get(), dataset_path, "unit", string_type.get(), string_type.get(),
                         &unit_pointer);
}

template <typename Value>
std::vector<Value> H5File::read_dataset(std::string_view dataset_path, hid_t memory_type) const {
  const std::string path = normalized(dataset_path);
  const std::string what = fmt::format("read dataset '{}'", path);
  H5DatasetHandle dataset(checked(H5Dopen2(file_.get(), path.c_str(), H5P_DEFAULT), what, path_));
  H5DataspaceHandle space(checked(H5Dget_space(dataset.get()), what, path_));
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  if (count < 0) {
    throw_h5_error(what, path_);
  }
  std::vector<Value> values(static_cast<std::size_t>(count));
  if (count > 0) {
    checked_status(H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), what,
                   path_);
  }
  return values;
}

std::vector<double> H5File::read_doubles(std::string_view dataset_path) const {
  return read_dataset<double>(dataset_path, H5T_NATIVE_DOUBLE);
}

std::vector<std::int64_t> H5File::read_int64s(std::string_view dataset_path) const {
  return read_dataset<std::int64_t>(dataset_path, H5T_NATIVE_INT64);
}

std::vector<std::byte> H5File::read_bytes(std::string_view dataset_path) const {
  return read_dataset<std::byte>(dataset_path, H5T_NATIVE_UINT8);
}

std::vector<std::size_t> H5File::read_dims(std::string_view dataset_path) const {
  const std::string path = normalized(dataset_path);
  const std::string what = fmt::format("read the shape of dataset '{}'", path);
  H5DatasetHandle dataset(checked(H5Dopen2(file_.get(), path.c_str(), H5P_DEFAULT), what, path_));
  H5DataspaceHandle space(checked(H5Dget_space(dataset.get()), what, path_));
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) {
    throw_h5_error(what, path_);
  }
  std::vector<hsize_t> extent(static_cast<std::size_t>(rank));
  checked_status(H5Sget_simple_extent_dims(space.get(), extent.data(), nullptr), what, path_);
  return {extent.begin(), extent.end()};
}

H5AttributeHandle H5File::open_attribute(std::string_view object_path, std::string_view name) const {
  const std::string path = normalized(object_path);
  const std::string attribute_name(name);
  return H5AttributeHandle(
      checked(H5Aopen_by_name(file_.get(), path.c_str(), attribute_name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
              fmt::format("open attribute '{}' of '{}'", name, path), path_));
}

namespace {

// Throws unless `attribute` holds exactly one value.
void require_scalar(hid_t attribute, std::string_view what, const std::filesystem::path& file) {
  H5DataspaceHandle space(checked(H5Aget_space(attribute), what, file));
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  if (count != 1) {
    throw std::runtime_error(fmt::format("HDF5 error in '{}': cannot {}: it holds {} values, not one",
                                         file.string(), what, count));
  }
}

}  // namespace

std::string H5File::read_string_attribute(std::string_view object_path, std::string_view name) const {
  const std::string what = fmt::format("read string attribute '{}' of '{}'", name, normalized(object_path));
  H5AttributeHandle attribute = open_attribute(object_path, name);
  require_scalar(attribute.get(), what, path_);
  H5DatatypeHandle type(checked(H5Aget_type(attribute.get()), what, path_));
  if (H5Tget_class(type.get()) != H5T_STRING) {
    throw std::runtime_error(
        fmt::format("HDF5 error in '{}': cannot {}: not a string", path_.string(), what));
  }
  H5DatatypeHandle memory_type(checked(H5Tcopy(H5T_C_S1), what, path_));
  checked_status(H5Tset_cset(memory_type.get(), H5Tget_cset(type.get())), what, path_);
  const htri_t variable_length = H5Tis_variable_str(type.get());
  if (variable_length < 0) {
    throw_h5_error(what, path_);
  }
  if (variable_length > 0) {
    checked_status(H5Tset_size(memory_type.get(), H5T_VARIABLE), what, path_);
    char* text = nullptr;
    checked_status(H5Aread(attribute.get(), memory_type.get(), &text), what, path_);
    std::string value = text != nullptr ? text : "";
    H5free_memory(text);
    return value;
  }
  // Fixed length (h5py's numpy bytes, older writers): one extra byte so that a
  // space- or NUL-padded value converts to NUL-terminated without losing its last char.
  const std::size_t size = H5Tget_size(type.get());
  checked_status(H5Tset_size(memory_type.get(), size + 1), what, path_);
  std::string buffer(size + 1, '\0');
  checked_status(H5Aread(attribute.get(), memory_type.get(), buffer.data()), what, path_);
  buffer.resize(std::strlen(buffer.c_str()));
  return buffer;
}

double H5File::read_double_attribute(std::string_view object_path, std::string_view name) const {
  const std::string what = fmt::format("read numeric attribute '{}' of '{}'", name, normalized(object_path));
  H5AttributeHandle attribute = open_attribute(object_path, name);
  require_scalar(attribute.get(), what, path_);
  H5DatatypeHandle type(checked(H5Aget_type(attribute.get()), what, path_));
  const H5T_class_t type_class = H5Tget_class(type.get());
  if (type_class != H5T_FLOAT && type_class != H5T_INTEGER) {
    throw std::runtime_error(
        fmt::format("HDF5 error in '{}': cannot {}: not a number", path_.string(), what));
  }
  double value = 0.0;
  checked_status(H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &value), what, path_);
  return value;
}

std::int64_t H5File::read_int64_attribute(std::string_view object_path, std::string_view name) const {
  const std::string what = fmt::format("read integer attribute '{}' of '{}'", name, normalized(object_path));
  H5AttributeHandle attribute = open_attribute(object_path, name);
  require_scalar(attribute.get(), what, path_);
  H5DatatypeHandle type(checked(H5Aget_type(attribute.get()), what, path_));
  if (H5Tget_class(type.get()) != H5T_INTEGER) {
    throw std::runtime_error(
        fmt::format("HDF5 error in '{}': cannot {}: not an integer", path_.string(), what));
  }
  std::int64_t value = 0;
  checked_status(H5Aread(attribute.get(), H5T_NATIVE_INT64, &value), what, path_);
  return value;
}

}  // namespace dem::io
