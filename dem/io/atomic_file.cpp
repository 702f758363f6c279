// AtomicFile: write aside, check every call, fsync, rename; see atomic_file.hpp.
#include "dem/io/atomic_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace dem::io {

namespace {

std::atomic<unsigned> temporary_counter{0};

std::filesystem::path folder_of(const std::filesystem::path& path) {
  return path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
}

// True when `path` exists and is not a regular file (or a link to one): a device, FIFO, socket.
bool is_special_target(const std::filesystem::path& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return false;
  return !S_ISREG(info.st_mode) && !S_ISDIR(info.st_mode);
}

// fsync(2) of a device or pipe may fail with EINVAL/ENOTSUP: nothing to make durable there.
bool fsync_not_applicable(int error_number) {
  return error_number == EINVAL || error_number == ENOTSUP || error_number == EROFS;
}

}  // namespace

AtomicFile::AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
  if (path_.empty()) throw WriteError("cannot write '': empty file name");
  if (is_special_target(path_)) {
    descriptor_ = ::open(path_.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (descriptor_ < 0) fail("open", errno);
    return;
  }
  std::error_code ec;
  if (path_.has_parent_path()) {
    std::filesystem::create_directories(path_.parent_path(), ec);
    if (ec) {
      throw WriteError(
          fmt::format("cannot write '{}': cannot create its folder ({})", path_.string(), ec.message()));
    }
  }
  temporary_ = folder_of(path_) / fmt::format(".{}.tmp.{}.{}", path_.filename().string(), ::getpid(),
                                              temporary_counter.fetch_add(1));
  descriptor_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (descriptor_ < 0) {
    const int error_number = errno;
    temporary_.clear();  // not ours: never remove it
    fail("create a temporary file beside it", error_number);
  }
}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : path_(std::move(other.path_)),
      temporary_(std::move(other.temporary_)),
      descriptor_(std::exchange(other.descriptor_, -1)),
      committed_(std::exchange(other.committed_, true)) {
  other.temporary_.clear();
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  if (descriptor_ >= 0) ::close(descriptor_);
  descriptor_ = -1;
  if (!temporary_.empty()) ::unlink(temporary_.c_str());
  temporary_.clear();
  committed_ = true;  // nothing more to do, nothing more allowed
}

void AtomicFile::fail(std::string_view what, int error_number) {
  discard();
  throw WriteError(
      fmt::format("cannot write '{}': {} failed: {}", path_.string(), what, std::strerror(error_number)));
}

void AtomicFile::write(std::span<const std::byte> bytes) {
  if (descriptor_ < 0) throw WriteError(fmt::format("cannot write '{}': file is closed", path_.string()));
  const auto* data = reinterpret_cast<const char*>(bytes.data());
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t written = ::write(descriptor_, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      fail("write", errno);
    }
    if (written == 0) fail("write", ENOSPC);  // no progress and no error: treat as a full device
    data += written;
    left -= static_cast<std::size_t>(written);
  }
}

void AtomicFile::write(std::string_view text) {
  write(std::span(reinterpret_cast<const std::byte*>(text.data()), text.size()));
}

void AtomicFile::commit() {
  if (descriptor_ < 0) throw WriteError(fmt::format("cannot write '{}': file is closed", path_.string()));
  if (::fsync(descriptor_) != 0 && !(temporary_.empty() && fsync_not_applicable(errno))) fail("fsync", errno);
  const int descriptor = std::exchange(descriptor_, -1);
  if (::close(descriptor) != 0) fail("close", errno);
  if (temporary_.empty()) {  // written in place
    committed_ = true;
    return;
  }
  if (::rename(temporary_.c_str(), path_.c_str()) != 0) fail("rename of the temporary file", errno);
  temporary_.clear();
  committed_ = true;
  // The rename is durable once the folder's entry is on disk.
  const int folder = ::open(folder_of(path_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (folder < 0) {
    throw WriteError(fmt::format("cannot write '{}': open of its folder failed: {}", path_.string(),
                                 std::strerror(errno)));
  }
  const bool synced = ::fsync(folder) == 0 || fsync_not_applicable(errno);
  const int sync_error = errno;
  ::close(folder);
  if (!synced) {
    throw WriteError(fmt::format("cannot write '{}': fsync of its folder failed: {}", path_.string(),
                                 std::strerror(sync_error)));
  }
}

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  AtomicFile file(path);
  file.write(content);
  file.commit();
}

void write_file_atomically(const std::filesystem::path& path, std::span<const std::byte> content) {
  AtomicFile file(path);
  file.write(content);
  file.commit();
}

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(AtomicFile&)>& writer) {
  AtomicFile file(path);
  writer(file);
  file.commit();
}

}  // namespace dem::io
